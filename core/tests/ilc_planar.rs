//! Learning control on paper 000's circle, run on the full planar simulator (FE plate
//! modes, PPCA hysteresis and creep, probe noise, thermal drift) with a law designed on the
//! controller-plus-first-order-servo model: the learned error falls trial by trial and the
//! tracking beats the plain closed loop.

use flexstage_core::stages::planar_3dof::circle_ilc::{run_circle_ilc, IlcCircleConfig};
use flexstage_core::stages::planar_3dof::circle_run::LoopMode;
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

#[test]
fn paper_loop_learns_the_8_um_s_circle_trial_by_trial() {
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(3).unwrap();
    let r = run_circle_ilc(&s, Some(cal), &config(&s, 8e-6, 0.5), 3).unwrap();
    let c = r.convergence;
    assert!(c.spectral_radius.unwrap() < 1.0 && c.norm < 1.0, "{c:?}");
    let f: Vec<f64> = r.trials.iter().map(|t| t.filtered_error_rms_m).collect();
    // The repeatable error falls at every update until it meets what the 40 nm probe noise
    // leaves through Q (≈ 1.7 nm); it has fallen 20-fold after 10 updates.
    for j in 1..f.len() {
        assert!(f[j] < f[j - 1] || f[j] < 2.5e-9, "trial {j}: {f:?}");
    }
    assert!(f[10] < f[0] / 20.0, "{f:?}");
    // Accuracy on the probes averaged over the last five trials: ≥ 10× the plain loop's.
    let plain = r.trials[0].measured.tracking_accuracy_m;
    assert!(
        r.averaged.tracking_accuracy_m < plain / 10.0,
        "averaged {:?} vs plain {plain}",
        r.averaged
    );
    // With the paper's gains the feedback puts probe noise into the motion: the true radial
    // precision stays at the plain loop's ≈ 15 nm — learning removes only what repeats.
    let p0 = r.trials[0].truth.tracking_precision_m;
    let p10 = r.trials[10].truth.tracking_precision_m;
    assert!(
        (10e-9..20e-9).contains(&p10) && (p10 / p0 - 1.0).abs() < 0.1,
        "{p0} {p10}"
    );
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
