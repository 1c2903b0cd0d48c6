//! Unit tests of the APA model.

use super::*;

const DT: f64 = 1e-4;

fn quiet() -> ApaParams {
    ApaParams {
        sg_noise_rms_m: 0.0,
        ..Default::default()
    }
}

/// Quasi-static free actuator: ramp the voltage slowly (1000 R C per step) and return
/// (V, δp) pairs.
fn ramp(apa: &mut Apa, from: f64, to: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let v = from + (to - from) * k as f64 / n as f64;
            let mut o = apa.step(DT, v, 0.0);
            for _ in 0..20 {
                o = apa.step(DT, v, 0.0);
            }
            (o.voltage_v, o.free_displacement_m)
        })
        .collect()
}

#[test]
fn defaults_validate_and_bad_fields_are_named() {
    ApaParams::default().validate().unwrap();
    let p = ApaParams {
        capacitance_f: -1.0,
        ..Default::default()
    };
    assert!(p
        .validate()
        .unwrap_err()
        .to_string()
        .contains("`capacitance_f` = -1"));
    let p = ApaParams {
        voltage_min_v: 5.0,
        ..Default::default()
    };
    assert!(Apa::new(p, 0)
        .unwrap_err()
        .to_string()
        .contains("voltage_min_v"));
    let e = serde_json::from_str::<ApaParams>(r#"{"stroke": 1}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `stroke`"), "{e}");
}

#[test]
fn datasheet_figures_follow_from_the_parameters() {
    let p = ApaParams::default();
    // 120 µm free stroke over −20…150 V (the catalogue name), 1.55 N/µm short circuit.
    assert!(
        (p.free_stroke_m() / 120e-6 - 1.0).abs() < 1e-3,
        "{}",
        p.free_stroke_m()
    );
    let ke = p.short_circuit_stiffness_n_per_m();
    assert!((ke - 1.0 / (1.0 / 2.0e6 + 0.25016f64.powi(2) * 2.2978e-6)).abs() < 1e-6);
    assert!((ke / 1.553e6 - 1.0).abs() < 1e-3, "{ke}");
    assert!((p.blocked_force_n() - ke * p.free_stroke_m()).abs() < 1e-9);
    // Round trip through the short-circuit description.
    let q = p.with_short_circuit_stiffness(ke).unwrap();
    assert!((q.stiffness_n_per_m / 2.0e6 - 1.0).abs() < 1e-12);
    assert!(p.with_short_circuit_stiffness(1e9).is_err());
}

#[test]
fn free_stroke_is_alpha_c_delta_v_on_the_major_loop() {
    let p = quiet();
    let mut apa = Apa::new(p.clone(), 1).unwrap();
    // Cycle once to settle on the major loop, then measure the end points.
    ramp(&mut apa, 0.0, p.voltage_max_v, 50);
    ramp(&mut apa, p.voltage_max_v, p.voltage_min_v, 50);
    let up = ramp(&mut apa, p.voltage_min_v, p.voltage_max_v, 200);
    let span = up.last().unwrap().1 - up[0].1;
    assert!((span / p.free_stroke_m() - 1.0).abs() < 1e-6, "{span:e}");
}

#[test]
fn loop_has_the_piezo_sense_and_the_stated_width() {
    let p = quiet();
    let mut apa = Apa::new(p.clone(), 1).unwrap();
    ramp(&mut apa, 0.0, p.voltage_max_v, 50);
    ramp(&mut apa, p.voltage_max_v, p.voltage_min_v, 50);
    let n = 400;
    let up = ramp(&mut apa, p.voltage_min_v, p.voltage_max_v, n);
    let mut down = ramp(&mut apa, p.voltage_max_v, p.voltage_min_v, n);
    down.reverse();
    // Same voltages on both branches; the descending branch lies above (displacement lags).
    let width = up
        .iter()
        .zip(&down)
        .map(|(u, d)| {
            assert!((u.0 - d.0).abs() < 1e-9);
            assert!(d.1 >= u.1 - 1e-15, "at {} V: up {} down {}", u.0, u.1, d.1);
            d.1 - u.1
        })
        .fold(0.0, f64::max);
    let fraction = width / p.free_stroke_m();
    // The reflection q − Γ[q] keeps the opening to first order in the loop width.
    assert!((fraction - 0.12).abs() < 0.02, "width fraction {fraction}");
    // Monotone branches: V_C(q) increasing.
    assert!(up.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-15));
}

#[test]
fn direct_effect_load_generates_charge_and_compresses_the_gauge() {
    let p = quiet();
    let mut apa = Apa::new(
        ApaParams {
            hysteresis_fraction: 0.0,
            ..p.clone()
        },
        1,
    )
    .unwrap();
    // Short circuit (0 V) under a 10 N compression: q = −C̄ α F; the gauge sees the
    // short-circuit compliance 1/k_E.
    let mut o = apa.step(DT, 0.0, 10.0);
    for _ in 0..200 {
        o = apa.step(DT, 0.0, 10.0);
    }
    let q = -p.capacitance_f * p.charge_gain_m_per_c * 10.0;
    assert!((o.charge_c / q - 1.0).abs() < 1e-9, "{} vs {q}", o.charge_c);
    let k_e = p.short_circuit_stiffness_n_per_m();
    assert!((o.sg_reading_m + 10.0 / k_e).abs() < 1e-15 + 1e-9 * 10.0 / k_e);
}

#[test]
fn electrical_step_response_has_the_rc_time_constant() {
    let p = ApaParams {
        hysteresis_fraction: 0.0,
        ..quiet()
    };
    let mut apa = Apa::new(p.clone(), 1).unwrap();
    let tau = p.time_constant_s();
    let dt = tau / 10.0;
    let mut o = apa.step(dt, 100.0, 0.0);
    for _ in 1..10 {
        o = apa.step(dt, 100.0, 0.0);
    }
    // After one time constant: 1 − e^{−1} of the final charge.
    let final_q = p.capacitance_f * 100.0;
    assert!((o.charge_c / final_q - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
}

#[test]
fn voltage_never_leaves_the_range() {
    let mut apa = Apa::new(ApaParams::default(), 3).unwrap();
    for &v in &[1e6, -1e6, f64::NAN, f64::INFINITY, 151.0, -20.5, 80.0] {
        for _ in 0..50 {
            let o = apa.step(DT, v, 0.0);
            assert!(
                (-20.0..=150.0).contains(&o.voltage_v),
                "{v}: {}",
                o.voltage_v
            );
            assert_eq!(o.saturated, !(-20.0..=150.0).contains(&v));
        }
    }
    // NaN holds the last applied voltage.
    apa.step(DT, 42.0, 0.0);
    assert_eq!(apa.step(DT, f64::NAN, 0.0).voltage_v, 42.0);
}

#[test]
fn same_seed_is_bit_identical_and_reset_replays() {
    let run = |a: &mut Apa| -> Vec<u64> {
        (0..3000)
            .flat_map(|k| {
                let o = a.step(DT, 60.0 * (k as f64 * 0.01).sin() + 40.0, 2.0);
                [o.charge_c.to_bits(), o.sg_reading_m.to_bits()]
            })
            .collect()
    };
    let mut a = Apa::new(ApaParams::default(), 9).unwrap();
    let mut b = Apa::new(ApaParams::default(), 9).unwrap();
    let ra = run(&mut a);
    assert_eq!(ra, run(&mut b));
    a.reset();
    assert_eq!(ra, run(&mut a));
}
