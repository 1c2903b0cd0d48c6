//! The DFM stage's (paper 003) position loop as a sampled model, for the gain check of its
//! `controller` node: the force on the motion head held over each control period (the node
//! chain's zero-order hold) into the two-mass mechanics of the URDF, damped by the mechanism
//! and by the amplifier's back-EMF current (the coil is driven), read at the motion head. The
//! DAC, encoder quantisation and the current limit are left out: they bound the signals, not
//! the loop's linear stability.

use nalgebra::DVector;

use super::sampled_loop::SampledLoop;
use super::state_space::transfer_function;
use crate::linear_dynamics::DiscreteMechanics;
use crate::stages::dfm_1dof::DfmSetup;

/// The loop model of `setup` at the control rate `rate_hz` [Hz]: force [N] → head x_p [m].
pub fn dfm_loop(setup: &DfmSetup, rate_hz: f64) -> Result<SampledLoop, String> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(format!("dfm loop model: rate_hz {rate_hz} must be > 0"));
    }
    let m = &setup.model;
    let zeta = setup.params.stage_sim.mechanical_damping_ratio;
    let c = m
        .total_damping(zeta, setup.chain().electrical_damping())
        .map_err(|e| e.to_string())?;
    let dt = 1.0 / rate_hz;
    let d = DiscreteMechanics::new(
        &m.mass_matrix(),
        &c,
        &m.stiffness_matrix(),
        &m.input_matrix(),
        dt,
    )
    .map_err(|e| e.to_string())?;
    // State [x_s, x_p, ẋ_s, ẋ_p]: the encoder reads the head, x_p.
    let out = DVector::from_vec(vec![0.0, 1.0, 0.0, 0.0]);
    let plant = transfer_function(&d.ad, &d.bd.column(0).into_owned(), &out)?;
    Ok(SampledLoop {
        plant,
        dt,
        what: format!("dfm loop model: PID, force held over {:.0} µs into the two-mass mechanics with back-EMF damping", dt * 1e6),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::pid::PidGains;
    use crate::stages::dfm_1dof::ziegler_nichols::{classic_pid, find_ultimate_gain};
    use crate::stages::dfm_1dof::{params::DfmParams, stage};

    fn setup() -> DfmSetup {
        DfmSetup::load(stage::URDF.text, "urdf", stage::PARAMS.text, "params").unwrap()
    }

    fn p_only(kp: f64) -> PidGains {
        PidGains {
            kp,
            ki: 0.0,
            kd: 0.0,
            derivative_filter_s: 0.0,
        }
    }

    #[test]
    fn p_loop_margin_is_the_ultimate_gain_the_simulated_ziegler_nichols_trials_find() {
        // The node set's loop: 2 kHz, 3 periods of delay. The ZN search runs the fixed-step
        // simulator (DAC, encoder, noise, current limit) and measures envelope growth; the
        // model's Schur–Cohn margin of a unit P gain is the same ultimate gain if both are right.
        let mut s = setup();
        let rate = DfmParams::default().controller.rate_hz;
        s.params.controller.sample_time = 1.0 / rate;
        s.params.controller.loop_delay_samples = 3;
        let ku_sim = find_ultimate_gain(&s, 0).unwrap();
        let l = dfm_loop(&s, rate).unwrap();
        let ku_model = l.gain_margin(&p_only(1.0), 3);
        println!(
            "K_u: model {ku_model:.0} N/m, simulated ZN trials {:.0} N/m",
            ku_sim.ku
        );
        assert!(
            (ku_model / ku_sim.ku - 1.0).abs() < 0.05,
            "{ku_model} vs {}",
            ku_sim.ku
        );
        // The ZN classic PID the node tunes itself to keeps margin; 1e9 gains do not.
        let g = classic_pid(&ku_sim, s.params.controller.derivative_filter_ratio);
        let gm = l.gain_margin(&g, 3);
        println!(
            "ZN classic PID kp {:.0} ki {:.0} kd {:.2}: gain margin {gm:.3}",
            g.kp, g.ki, g.kd
        );
        assert!(gm > 1.3, "{gm}");
        // P alone at 0.6·K_u (the ZN P rule) leaves the margin 1/0.6.
        let gm_p = l.gain_margin(&p_only(0.6 * ku_model), 3);
        assert!((gm_p - 1.0 / 0.6).abs() < 0.01, "{gm_p}");
        assert!(l
            .check(&p_only(1e9), 3, 1.2)
            .unwrap_err()
            .contains("unstable"));
        assert!(l.check(&PidGains { ki: 1e9, ..g }, 3, 1.2).is_err());
    }
}
