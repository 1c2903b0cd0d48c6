//! The APA tripod's (paper 001) flatness loop as a sampled model, for the K_fl check of its
//! `controller` node: the electromechanical model (27) with the error integral, the law of
//! Eq. 33 as a state feedback (`flatness::feedback_matrix`; the kinematics node's model
//! inversion makes the controller's flat command this voltage), the voltage held over each
//! control period, and the node chain's transport delay. The estimate is taken as exact (the
//! fusion's filters are left out); K_fl enters the feedback linearly, so the margin is the
//! factor by which all of K_fl may grow.

use nalgebra::DMatrix;

use super::state_feedback::{zoh, StateFeedbackLoop};
use crate::stages::tripod_3axis::electromech::ElectromechModel;
use crate::stages::tripod_3axis::flatness::{feedback_matrix, open_loop_matrices, FlatnessGains};

/// The loop of `model` with K_fl = `k_fl` [1/s] at `rate_hz` [Hz] and `delay` periods.
pub fn tripod_loop(
    model: &ElectromechModel,
    k_fl: [f64; 3],
    rate_hz: f64,
    delay: usize,
) -> Result<StateFeedbackLoop, String> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(format!("tripod loop model: rate_hz {rate_hz} must be > 0"));
    }
    let gains = FlatnessGains::new(model).map_err(|e| e.to_string())?;
    let (a, b) = open_loop_matrices(model);
    let f = feedback_matrix(model, &gains, k_fl);
    let a = DMatrix::from_iterator(12, 12, a.iter().copied());
    let b = DMatrix::from_iterator(12, 3, b.iter().copied());
    let (ad, bd) = zoh(&a, &b, 1.0 / rate_hz);
    Ok(StateFeedbackLoop {
        ad,
        bd,
        f: DMatrix::from_iterator(3, 12, f.iter().copied()),
        delay,
    })
}

/// Ok(margin) if K_fl = `k_fl` keeps the loop stable with at least `min_gain_margin`, else
/// the reason.
pub fn check_k_fl(
    model: &ElectromechModel,
    k_fl: [f64; 3],
    rate_hz: f64,
    delay: usize,
    min_gain_margin: f64,
) -> Result<f64, String> {
    let gm = tripod_loop(model, k_fl, rate_hz, delay)?.gain_margin();
    let why = if gm == 0.0 {
        "the closed loop is unstable".to_string()
    } else if gm < min_gain_margin {
        format!("gain margin {gm:.3} is below the required {min_gain_margin:.3}")
    } else {
        return Ok(gm);
    };
    Err(format!(
        "K_fl {k_fl:?} 1/s refused: {why} (tripod loop model: Eq. 33 as state feedback on (27), voltage held over {:.0} µs, {delay} periods delay)",
        1e6 / rate_hz
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::tripod_3axis::{stage, TripodSetup};

    #[test]
    fn node_k_fl_has_margin_and_huge_k_fl_is_unstable() {
        let s = TripodSetup::load(stage::URDF.text, "urdf", stage::PARAMS.text, "params").unwrap();
        let m = &s.model;
        // Without delay at a fast rate, the discrete loop's poles approach the continuous
        // error dynamics (35): the plant's poles and −K_fl, stable for any K_fl > 0.
        let l = tripod_loop(m, [200.0; 3], 10_000.0, 0).unwrap();
        assert!(l.radius(1.0) < 1.0);
        for d in 0..5 {
            let g = tripod_loop(m, [25.0; 3], 1000.0, d).unwrap().gain_margin();
            println!("K_fl 25 1/s at 1 kHz, delay {d} periods: gain margin {g:.3}");
        }
        // The law cancels the model (Eq. 35): each axis' error obeys ė = −K_fl·e, so the
        // sampled loop is the integrator of stability.rs's test with gain K_fl·T: margin
        // 2/(K_fl·T) without delay, 1/(K_fl·T) with one period.
        for (d, want) in [(0, 2.0 / 0.025), (1, 1.0 / 0.025)] {
            let g = tripod_loop(m, [25.0; 3], 1000.0, d).unwrap().gain_margin();
            assert!((g / want - 1.0).abs() < 0.02, "delay {d}: {g} vs {want}");
        }
        let gm = check_k_fl(m, [25.0; 3], 1000.0, 3, 1.2).unwrap();
        assert!(gm > 1.2, "{gm}");
        let e = check_k_fl(m, [1e9, 25.0, 25.0], 1000.0, 3, 1.2).unwrap_err();
        assert!(e.contains("unstable"), "{e}");
    }
}
