//! A candidate extension and what the library needs to know about the data to offer one: the
//! types the open-loop library ([`super::library`]) and the closed-loop axis's own
//! ([`super::closed_loop::effects`]) share.

use super::effect::Effect;

/// One candidate: the effect (params = a start) and how to fit it.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// The extension with its starting parameters.
    pub effect: Effect,
    /// Further starting points tried by the screen.
    pub starts: Vec<Vec<f64>>,
    /// Typical size of each parameter.
    pub scale: Vec<f64>,
    /// Bounds of each parameter.
    pub bounds: Vec<(f64, f64)>,
}

/// What the library needs to know about the data.
pub struct DataStats<'a> {
    /// Sample interval [s].
    pub dt_s: f64,
    /// Training duration [s].
    pub duration_s: f64,
    /// Training commands per actuator [cmd unit].
    pub cmd: Vec<&'a [f64]>,
    /// Simulated actuator displacement (before DLM) on the training part [m].
    pub actuator: Vec<&'a [f64]>,
    /// Current residual on the training part per sensor [sensor unit].
    pub residual: Vec<&'a [f64]>,
    /// Measured RMS per sensor on the training part [sensor unit].
    pub meas_rms: Vec<f64>,
}
