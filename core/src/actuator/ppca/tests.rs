//! Unit tests of the PPCA model.

use super::*;
use std::f64::consts::PI;

/// The physics step of the flexstage simulation: 1/12.4 kHz [s].
const DT: f64 = 1.0 / 12_400.0;

fn ppca() -> Ppca {
    Ppca::new(PpcaParams::default(), 7).unwrap()
}

/// Run the servo at a constant command for `seconds`, returning the last output.
fn hold(p: &mut Ppca, command: f64, seconds: f64) -> PpcaOutput {
    let mut out = p.step_servo(DT, command);
    for _ in 1..(seconds / DT).round() as usize {
        out = p.step_servo(DT, command);
    }
    out
}

#[test]
fn defaults_validate_and_bad_fields_are_named() {
    PpcaParams::default().validate().unwrap();
    let p = PpcaParams {
        stiffness_n_per_m: -1.0,
        ..Default::default()
    };
    let e = p.validate().unwrap_err();
    assert!(e.to_string().contains("`stiffness_n_per_m` = -1"), "{e}");
    let p = PpcaParams {
        amplifier_bandwidth_hz: 100.0,
        ..Default::default()
    };
    assert!(p
        .validate()
        .unwrap_err()
        .to_string()
        .contains("amplifier_bandwidth_hz"));
    let p = PpcaParams {
        sgs_noise_rms_m: f64::NAN,
        ..Default::default()
    };
    assert!(Ppca::new(p, 0)
        .unwrap_err()
        .to_string()
        .contains("sgs_noise_rms_m"));
    let json = r#"{"closed_loop_stroke_m": 4.5e-5, "stroke": 1}"#;
    let e = serde_json::from_str::<PpcaParams>(json).unwrap_err();
    assert!(e.to_string().contains("unknown field `stroke`"), "{e}");
    let p: PpcaParams = serde_json::from_str(r#"{"servo_bandwidth_hz": 150}"#).unwrap();
    assert_eq!(p.servo_bandwidth_hz, 150.0);
    assert_eq!(p.closed_loop_stroke_m, 45e-6);
}

#[test]
fn open_loop_travel_at_100_v_is_ten_percent_above_the_stroke() {
    let mut p = ppca();
    // 50 ms ramp 0 → 100 V: short against creep's 0.1 s element, so mostly hysteresis.
    let n = (0.05 / DT) as usize;
    let mut out = p.step_open_loop(DT, 0.0);
    for k in 0..=n {
        out = p.step_open_loop(DT, 100.0 * k as f64 / n as f64);
    }
    for _ in 0..20 {
        out = p.step_open_loop(DT, 100.0);
    }
    let travel = out.nominal_displacement_m;
    assert!((travel / 49.5e-6 - 1.0).abs() < 0.01, "travel {travel:e}");
}

#[test]
fn servo_step_settles_within_1_nm_after_20_ms() {
    let mut p = ppca();
    hold(&mut p, 20e-6, 2.0);
    // 5 µm step. Residual after 20 ms: the type-1 loop follows the creep ramp (fastest
    // element τ = 0.1 s: ≈ 0.015·5 µm/0.1 s·e^{−0.2}, plus the slower ones still creeping
    // from the hold, ≈ 0.73 µm/s) with lag 1/ω_c ≈ 0.8 ms ⇒ ≈ 0.6 nm; the hold made creep
    // pull the voltage back, so the step starts at a reversal where the hysteresis slope is
    // its lowest (≈ 0.77) and the loop ≈ 25 % slower ⇒ ≈ 0.75 nm expected, 1 nm asserted.
    let n_settle = (0.020 / DT).round() as usize;
    for k in 0..(2 * n_settle) {
        let out = p.step_servo(DT, 25e-6);
        if k >= n_settle {
            let err = out.nominal_displacement_m - 25e-6;
            assert!(err.abs() < 1e-9, "step {k}: error {err:e} m");
        }
    }
    // Without settling time the error is still large: the test can fail.
    let mut q = ppca();
    hold(&mut q, 20e-6, 2.0);
    let out = q.step_servo(DT, 25e-6);
    assert!((out.nominal_displacement_m - 25e-6).abs() > 1e-6);
}

#[test]
fn one_hertz_sine_lags_as_a_first_order_loop_of_the_stated_bandwidth() {
    let mut p = ppca();
    let f = 1.0;
    let r = |t: f64| 22.5e-6 + 20e-6 * (2.0 * PI * f * t).sin();
    let n = (3.0 / DT).round() as usize;
    let (mut s_ref, mut c_ref, mut s_out, mut c_out) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..n {
        let t0 = k as f64 * DT;
        let out = p.step_servo(DT, r(t0));
        let t1 = t0 + DT; // output is valid at the end of the step
        if t1 > 1.0 {
            let (s, c) = (2.0 * PI * f * t1).sin_cos();
            s_ref += (r(t1) - 22.5e-6) * s;
            c_ref += (r(t1) - 22.5e-6) * c;
            s_out += (out.nominal_displacement_m - 22.5e-6) * s;
            c_out += (out.nominal_displacement_m - 22.5e-6) * c;
        }
    }
    let lag = c_ref.atan2(s_ref) - c_out.atan2(s_out);
    // First-order lag atan(f/f_bw) plus half a step of zero-order hold on the command.
    let expected = (f / 200.0).atan() + PI * f * DT;
    assert!(
        (lag / expected - 1.0).abs() < 0.2,
        "lag {:.4}° vs {:.4}°",
        lag.to_degrees(),
        expected.to_degrees()
    );
}

#[test]
fn open_loop_sine_shows_the_stated_hysteresis_width() {
    let mut p = ppca();
    let f = 10.0; // fast against creep (τ ≥ 0.1 s), slow against the 3 kHz amplifier
    let n_cycle = (1.0 / (f * DT)).round() as usize;
    let mut cycle = Vec::new();
    for k in 0..4 * n_cycle {
        let v = 50.0 - 50.0 * (2.0 * PI * f * k as f64 * DT).cos();
        let out = p.step_open_loop(DT, v);
        if k >= 3 * n_cycle {
            cycle.push((out.voltage_v, out.nominal_displacement_m));
        }
    }
    let i_top = cycle
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
        .unwrap()
        .0;
    let rising = &cycle[..=i_top]; // voltage increasing
    let mut falling: Vec<_> = cycle[i_top..].to_vec();
    falling.reverse();
    let interp = |branch: &[(f64, f64)], v: f64| {
        let j = branch
            .partition_point(|s| s.0 < v)
            .clamp(1, branch.len() - 1);
        let (a, b) = (branch[j - 1], branch[j]);
        a.1 + (b.1 - a.1) * (v - a.0) / (b.0 - a.0)
    };
    let width = (1..100)
        .map(|v| interp(&falling, v as f64) - interp(rising, v as f64))
        .fold(0.0, f64::max);
    let y: Vec<f64> = cycle.iter().map(|s| s.1).collect();
    let span =
        y.iter().cloned().fold(f64::MIN, f64::max) - y.iter().cloned().fold(f64::MAX, f64::min);
    let fraction = width / span;
    // 0.12 from the hysteresis; creep's fastest element adds a little rate-dependent
    // opening at 10 Hz (≈ 0.003 estimated from its phase lag).
    assert!(
        (fraction - 0.12).abs() < 0.006,
        "loop width fraction {fraction}"
    );
    assert!((span - 49.5e-6).abs() < 0.03 * 49.5e-6, "span {span:e}");
}

#[test]
fn limits_hold_for_absurd_commands_and_nan_holds_the_last_command() {
    let params = PpcaParams::default();
    let mut p = Ppca::new(params.clone(), 3).unwrap();
    let in_range =
        |o: &PpcaOutput| (params.voltage_min_v..=params.voltage_max_v).contains(&o.voltage_v);
    for &(cmd, secs) in &[
        (1.0, 0.2),
        (-1.0, 0.2),
        (f64::INFINITY, 0.1),
        (45e-6, 30.0),
        (0.0, 0.5),
        (1e300, 0.1),
    ] {
        for _ in 0..(secs / DT) as usize {
            let o = p.step_servo(DT, cmd);
            assert!(in_range(&o), "cmd {cmd}: voltage {}", o.voltage_v);
            assert!(
                o.nominal_displacement_m < 46e-6,
                "displacement {}",
                o.nominal_displacement_m
            );
            if !(0.0..=45e-6).contains(&cmd) {
                assert!(o.saturated);
            }
        }
    }
    // After 30 s at full stroke, creep makes the return to 0 need negative volts.
    let mut q = Ppca::new(params.clone(), 3).unwrap();
    hold(&mut q, 45e-6, 30.0);
    let o = hold(&mut q, 0.0, 0.05);
    assert!(o.voltage_v < 0.0 && in_range(&o), "voltage {}", o.voltage_v);
    // NaN: hold the last valid command and flag it.
    let before = hold(&mut q, 30e-6, 0.5);
    for _ in 0..(0.05 / DT) as usize {
        let o = q.step_servo(DT, f64::NAN);
        assert!(o.saturated);
        assert!(
            (o.nominal_displacement_m - 30e-6).abs() < 2e-9,
            "{}",
            o.nominal_displacement_m
        );
    }
    assert!(!before.saturated);
    // Open loop: absurd voltage demands are clamped too.
    for &v in &[1e6, -1e6, f64::NAN] {
        for _ in 0..100 {
            let o = q.step_open_loop(DT, v);
            assert!(in_range(&o) && o.saturated);
        }
    }
}

#[test]
fn voltage_saturation_does_not_wind_up_the_integrator() {
    // A stack that cannot reach its stroke: 60 V max ≈ 29.7 µm.
    let params = PpcaParams {
        voltage_max_v: 60.0,
        ..Default::default()
    };
    let mut p = Ppca::new(params, 1).unwrap();
    let o = hold(&mut p, 45e-6, 1.0);
    assert_eq!(o.voltage_v, 60.0);
    assert!(o.saturated);
    // Back inside the reachable range: settles as fast as from an unsaturated state.
    let o = hold(&mut p, 10e-6, 0.02);
    assert!(
        (o.nominal_displacement_m - 10e-6).abs() < 5e-9,
        "{}",
        o.nominal_displacement_m
    );
}

#[test]
fn sgs_noise_and_drift_have_the_stated_statistics() {
    let params = PpcaParams {
        sgs_drift_m_per_sqrt_s: 1e-9,
        ..Default::default()
    };
    let mut p = Ppca::new(params, 11).unwrap();
    hold(&mut p, 20e-6, 0.5);
    // SGS − nominal = drift + noise. Noise: sample-to-sample differences remove the drift
    // (its increment per step is 1e-9·√dt ≈ 9 pm, < 1 % of the 141 pm difference noise).
    let n_int = (0.1 / DT).round() as usize;
    let (mut sum_dd2, mut count, mut drift_increments) = (0.0, 0, Vec::new());
    let mut prev: Option<f64> = None;
    let mut start_of_interval = None;
    for k in 0..(1000 * n_int) {
        let o = p.step_servo(DT, 20e-6);
        let e = o.sgs_reading_m - o.nominal_displacement_m;
        if let Some(pe) = prev {
            sum_dd2 += (e - pe).powi(2);
            count += 1;
        }
        prev = Some(e);
        if k % n_int == 0 {
            if let Some(s) = start_of_interval {
                drift_increments.push(p.drift_m - s);
            }
            start_of_interval = Some(p.drift_m);
        }
    }
    let noise_rms = (sum_dd2 / count as f64 / 2.0).sqrt();
    assert!(
        (noise_rms / 0.1e-9 - 1.0).abs() < 0.03,
        "noise {noise_rms:e}"
    );
    let var = drift_increments.iter().map(|d| d * d).sum::<f64>() / drift_increments.len() as f64;
    let expected = 1e-18 * (n_int as f64 * DT);
    assert!(
        (var / expected - 1.0).abs() < 0.15,
        "drift variance {var:e} vs {expected:e}"
    );
}

#[test]
fn invalid_dt_advances_nothing_and_mode_switch_is_bumpless() {
    let mut p = ppca();
    let before = hold(&mut p, 15e-6, 0.2);
    for dt in [0.0, -DT, f64::NAN] {
        let o = p.step_servo(dt, 30e-6);
        assert_eq!(o.nominal_displacement_m, before.nominal_displacement_m);
        assert_eq!(o.voltage_v, before.voltage_v);
    }
    // Open loop at 40 V, then the servo takes over at the present position: no jump.
    let mut o = p.step_open_loop(DT, 40.0);
    for _ in 0..(0.3 / DT) as usize {
        o = p.step_open_loop(DT, 40.0);
    }
    let o2 = p.step_servo(DT, o.sgs_reading_m);
    assert!(
        (o2.voltage_v - o.voltage_v).abs() < 0.01,
        "{} → {}",
        o.voltage_v,
        o2.voltage_v
    );
    assert!((o2.nominal_displacement_m - o.nominal_displacement_m).abs() < 1e-9);
}

#[test]
fn same_seed_is_bit_identical_and_reset_replays() {
    let cmd = |k: usize| {
        20e-6 + 10e-6 * (k as f64 * 0.003).sin() + if k.is_multiple_of(997) { 5e-6 } else { 0.0 }
    };
    let run = |p: &mut Ppca| -> Vec<u64> {
        (0..20_000)
            .flat_map(|k| {
                let o = if k < 15_000 {
                    p.step_servo(DT, cmd(k))
                } else {
                    p.step_open_loop(DT, 40.0)
                };
                [
                    o.nominal_displacement_m.to_bits(),
                    o.sgs_reading_m.to_bits(),
                    o.voltage_v.to_bits(),
                ]
            })
            .collect()
    };
    let mut a = Ppca::new(PpcaParams::default(), 42).unwrap();
    let mut b = Ppca::new(PpcaParams::default(), 42).unwrap();
    let ra = run(&mut a);
    assert_eq!(ra, run(&mut b));
    a.reset();
    assert_eq!(ra, run(&mut a));
    let mut c = Ppca::new(PpcaParams::default(), 43).unwrap();
    assert_ne!(ra, run(&mut c));
}
