//! Unit tests of the servo-valve model.

use super::*;

fn samples(dt: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..=(t_end / dt).round() as usize)
        .map(|k| k as f64 * dt)
        .collect();
    let y = t.iter().map(|&t| PAPER_STEP.phi0(t)).collect();
    (t, y)
}

#[test]
fn paper_step_fit_peaks_at_23_9_percent() {
    // docs/papers.md §3(e): peak 1.2385 at 0.193 s; 2 % settling 0.82 s, 5 % 0.42 s.
    let (t, y) = samples(1e-3, 3.0);
    let m = step_metrics(&t, &y);
    assert!(
        (m.overshoot - 0.2385).abs() < 5e-4 && (m.peak_time_s - 0.193).abs() < 2e-3,
        "{m:?}"
    );
    let five = crate::metrics::step::step_metrics(&t, &y, 0.0, 1.0, 0.05);
    let (s2, s5) = (m.settling_s.unwrap(), five.settling_s.unwrap());
    assert!(
        (s2 - 0.82).abs() < 0.01 && (s5 - 0.42).abs() < 0.01,
        "{s2} {s5}"
    );
}

#[test]
fn prony_recovers_the_oscillatory_pole_pair_and_the_bode_numbers() {
    let (_, y) = samples(1e-3, 2.0);
    let w1 = fit_oscillatory_poles(&y, 1e-3).unwrap();
    // β = 4, ω = 6.28 → ω_n = √(β² + ω²) = 7.446 rad/s, ζ = β/ω_n = 0.537.
    assert!(
        (w1.omega_n() - 7.4458).abs() < 1e-3 && (w1.zeta() - 0.5372).abs() < 1e-3,
        "{w1:?}"
    );
    assert!((w1.t1_s - 0.1343).abs() < 1e-4 && (w1.t2_s - 0.1443).abs() < 1e-4);
    // docs/papers.md §3(g): K = 1.98 gives 0 dB at 11 rad/s with 53° margin.
    // (Continuous loop, T0 → 0: the 1 ms DAC hold costs another 0.3°.)
    let p = design_pi(&w1, 0.0, 11.0, 53.0).unwrap();
    assert!((p.loop_gain - 1.97).abs() < 0.02, "{p:?}");
    let (wc, pm) = p.crossover_and_margin(&w1, 0.0).unwrap();
    assert!(
        (wc - 11.0).abs() < 1e-6 && (pm - 53.0).abs() < 1e-6,
        "{wc} {pm}"
    );
    // The stage's design: 50° (the paper's "≈ 50°") with a slow integral.
    let d = design_pi(&w1, 1e-3, 11.0, 50.0).unwrap();
    assert!(d.integral_time_s > 1.0 && d.integral_time_s < 2.5, "{d:?}");
    assert!(design_pi(&w1, 1e-3, 11.0, 70.0).is_err());
}

#[test]
fn bare_least_squares_step_fit_is_fast_and_misses_the_overshoot() {
    let (t, y) = samples(1e-3, 2.0);
    let (w, rms) =
        fit_step_least_squares(&t, &y, SecondOrderLink::from_modal(10.0, 0.5).unwrap()).unwrap();
    // Grid search in the prototype: ω_n ≈ 44.8 rad/s, ζ ≈ 0.70, rms 0.073.
    assert!(
        (w.omega_n() - 44.8).abs() < 1.0 && (w.zeta() - 0.70).abs() < 0.02,
        "{w:?}"
    );
    assert!((rms - 0.0734).abs() < 0.002, "{rms}");
    let tt: Vec<f64> = (0..3000).map(|k| k as f64 * 1e-3).collect();
    let yy: Vec<f64> = tt.iter().map(|&x| w.step(x)).collect();
    assert!(step_metrics(&tt, &yy).overshoot < 0.06);
}

#[test]
fn s_min_rule_gives_1_3_mm() {
    // Paper Sec. 7: w_max = 8 rad/s, f = 100 mm/min → s_min = 1.3 mm (1.309).
    assert!((s_min_paper_mm(100.0, 8.0) - 1.309).abs() < 1e-3);
    assert!((s_min_m(100e-3 / 60.0, 8.0) * 1e3 - s_min_paper_mm(100.0, 8.0)).abs() < 1e-12);
}

#[test]
fn discrete_valve_matches_the_analytic_step_and_respects_the_relief() {
    let w1 = SecondOrderLink::new(0.1343, 0.1443).unwrap();
    let mut v = ValveHydraulics::new(&w1, 1e-3, 250e5).unwrap();
    for k in 1..=2000 {
        let p = v.step(100e5);
        assert!((p / 100e5 - w1.step(k as f64 * 1e-3)).abs() < 1e-9, "k {k}");
    }
    // A step to the relief pressure would overshoot by 13.5 %: the valve limits it.
    let mut v = ValveHydraulics::new(&w1, 1e-3, 250e5).unwrap();
    let mut peak: f64 = 0.0;
    for _ in 0..3000 {
        peak = peak.max(v.step(250e5));
    }
    assert!(peak <= 250e5 && (v.pressure_pa() - 250e5).abs() < 1e3);
    let drv = ValveDriver {
        dac_bits: 12,
        dac_range_v: 10.0,
        driver_gain_a_per_v: 10.0,
        valve_gain_pa_per_a: 2.5e5,
    };
    assert_eq!(drv.max_demand_pa(), 250e5);
    let (i, clamped) = drv.current_for(300e5);
    assert!(clamped && (i * drv.valve_gain_pa_per_a - 250e5).abs() < 1e-6);
    let (i, clamped) = drv.current_for(123.4e5);
    assert!(
        !clamped && (i * drv.valve_gain_pa_per_a - 123.4e5).abs() <= 0.5 * 250e5 / 4095.0 + 1e-6
    );
    assert_eq!(drv.current_for(f64::NAN).0, 0.0);
}
