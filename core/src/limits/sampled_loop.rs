//! A PID around a sampled plant model with the node chain's transport delay: the loop whose
//! gain margin decides whether live gains are accepted. The plant comes from the stage's core
//! model (its own file builds it); this file only closes the loop and checks it.

use super::stability::{check_margin, gain_margin, Tf};
use crate::control::pid::PidGains;

/// One axis: the plant from the controller's output to the measured axis, sampled at the
/// control period.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    /// Plant N(q)/D(q), control output → measured axis (in the units of the gains).
    pub plant: Tf,
    /// Control period [s].
    pub dt: f64,
    /// What the model is, for the refusal's reason.
    pub what: String,
}

impl SampledLoop {
    /// The open loop PID · delay · plant with `delay` periods of transport delay.
    pub fn open_loop(&self, g: &PidGains, delay: usize) -> Tf {
        Tf::pid(g.kp, g.ki, g.kd, g.derivative_filter_s, self.dt)
            .series(&Tf::delay(delay.min(1000)))
            .series(&self.plant)
    }

    /// The gain margin of `g` [-] (0 = unstable).
    pub fn gain_margin(&self, g: &PidGains, delay: usize) -> f64 {
        gain_margin(&self.open_loop(g, delay))
    }

    /// Ok(gain margin) if the loop with `g` is stable with at least `min_gain_margin`, else
    /// the reason, naming the gains and the model.
    pub fn check(&self, g: &PidGains, delay: usize, min_gain_margin: f64) -> Result<f64, String> {
        check_margin(&self.open_loop(g, delay), min_gain_margin).map_err(|e| {
            format!(
                "kp {} ki {} kd {} refused: {e} ({}, {delay} periods delay)",
                g.kp, g.ki, g.kd, self.what
            )
        })
    }
}
