//! Learning control on paper 000's circle, run on the full planar simulator (FE plate
//! modes, PPCA hysteresis and creep, probe noise, thermal drift) with a law designed on the
//! controller-plus-first-order-servo model: the learned error falls trial by trial, and what
//! learning can and cannot remove is measured against the plain closed loop.

use flexstage_core::control::pid::PidGains;
use flexstage_core::stages::planar_3dof::circle_ilc::{run_circle_ilc, IlcCircleConfig};
use flexstage_core::stages::planar_3dof::circle_run::{run_circle, LoopMode};
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;

fn config(s: &PlanarSetup, speed: f64, gain: f64) -> IlcCircleConfig {
    IlcCircleConfig {
        circle: s.circle_config(LoopMode::Closed, speed, None),
        gain,
        q_cutoff_hz: 5.0,
        iterations: 10,
        lead: None,
        model_servo_hz: 200.0,
        average_last: 5,
    }
}

/// The feedback of the learning runs: integral action only, ≈ 1 Hz crossover — enough to hold
/// the thermal drift, too slow to pass the probe noise into the motion; the circle itself is
/// left to the learned table.
fn quiet_loop() -> PidGains {
    PidGains {
        kp: 0.0,
        ki: 6.0,
        kd: 0.0,
        derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * 30.0),
    }
}

#[test]
fn paper_loop_learns_the_8_um_s_circle_trial_by_trial() {
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(3).unwrap();
    let r = run_circle_ilc(&s, Some(cal), &config(&s, 8e-6, 0.5), 3).unwrap();
    let c = r.convergence;
    assert!(c.spectral_radius.unwrap() < 1.0 && c.norm < 1.0, "{c:?}");
    let f: Vec<f64> = r.trials.iter().map(|t| t.filtered_error_rms_m).collect();
    // The repeatable error falls at every update, 20-fold in ten.
    for j in 1..f.len() {
        assert!(f[j] < f[j - 1], "trial {j}: {f:?}");
    }
    assert!(f[10] < f[0] / 20.0, "{f:?}");
    let t: Vec<f64> = r.trials.iter().map(|t| t.truth_error_rms_m).collect();
    assert!(t[0] > 50e-9 && t[10] < 16e-9, "{t:?}");
    // With the paper's gains the feedback puts probe noise into the motion: the true radial
    // precision stays at the plain loop's ≈ 15 nm — learning removes only what repeats.
    let p0 = r.trials[0].truth.tracking_precision_m;
    let p10 = r.trials[10].truth.tracking_precision_m;
    assert!(
        (10e-9..20e-9).contains(&p10) && (p10 / p0 - 1.0).abs() < 0.1,
        "{p0} {p10}"
    );
    // Averaging five trials divides the 40 nm probe noise by √5 in the probe metric.
    let avg = r.averaged.tracking_precision_m;
    assert!((15e-9..20e-9).contains(&avg), "{avg}");
}

#[test]
fn quiet_loop_with_learning_tracks_the_8_um_s_circle_ten_times_below_the_probe_noise() {
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(3).unwrap();
    let mut plant = s.plant(3).unwrap();
    let plain = run_circle(
        &mut plant,
        &s.kin,
        &s.circle_config(LoopMode::Closed, 8e-6, Some(cal)),
    )
    .unwrap();
    let mut cfg = config(&s, 8e-6, 0.9);
    cfg.circle.pid = quiet_loop();
    let r = run_circle_ilc(&s, Some(cal), &cfg, 3).unwrap();
    let f: Vec<f64> = r.trials.iter().map(|t| t.filtered_error_rms_m).collect();
    // Falls at every update until the ≈ 9 nm floor the Q filter leaves.
    for j in 1..f.len() {
        assert!(f[j] < f[j - 1] || f[j] < 10e-9, "trial {j}: {f:?}");
    }
    assert!(f[10] < f[0] / 50.0, "{f:?}");
    let learned = r.trials[10];
    let plain_truth: Vec<[f64; 3]> = plain.samples.iter().map(|x| x.truth).collect();
    let plain_truth = plain.metrics_of(&plain_truth).unwrap();
    // True radial precision: below a tenth of the plain loop's probe figure (≈ 40 nm) and
    // over 4× below the plain loop's true precision (≈ 15 nm, its feedback passes noise).
    assert!(
        learned.truth.tracking_precision_m * 10.0 < plain.metrics.tracking_precision_m,
        "{:?} vs {:?}",
        learned.truth,
        plain.metrics
    );
    assert!(
        learned.truth.tracking_precision_m * 4.0 < plain_truth.tracking_precision_m,
        "{:?} vs {plain_truth:?}",
        learned.truth
    );
    // On the probes one trial still shows the probe noise, inside the paper's 39.9 nm.
    assert!(learned.measured.tracking_precision_m < 39.9e-9);
}

#[test]
fn a_gain_that_breaks_the_lifted_condition_is_refused() {
    let s = PlanarSetup::embedded().unwrap();
    let e = run_circle_ilc(&s, None, &config(&s, 8e-6, 2.5), 3)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("does not converge") && e.contains("gain 2.5"),
        "{e}"
    );
}
