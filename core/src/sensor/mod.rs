//! Sensor models: what a probe reports for a true displacement, with its bandwidth, noise,
//! quantisation and range. Each probe carries a name so that errors say which one failed.

pub mod capacitive;

pub use capacitive::{CapacitiveParams, CapacitiveProbe};

use thiserror::Error;

/// Errors of the sensor models. Every variant names the probe.
#[derive(Debug, Error, PartialEq)]
pub enum SensorError {
    /// The true displacement is outside the probe's measuring range: the reading is invalid.
    #[error("sensor `{probe}`: displacement {displacement_m:e} m is outside the measuring range [{min_m:e}, {max_m:e}] m")]
    OutOfRange {
        /// Probe name.
        probe: String,
        /// The displacement that was asked for [m].
        displacement_m: f64,
        /// Lowest measurable displacement [m].
        min_m: f64,
        /// Highest measurable displacement [m].
        max_m: f64,
    },
    /// The displacement to measure is NaN or infinite (an upstream fault).
    #[error("sensor `{probe}`: displacement {value} is not finite")]
    NotFinite {
        /// Probe name.
        probe: String,
        /// The value given.
        value: f64,
    },
    /// The time since the previous sample is negative or not finite.
    #[error("sensor `{probe}`: time step {dt_s} s must be finite and ≥ 0")]
    BadTimeStep {
        /// Probe name.
        probe: String,
        /// The step given [s].
        dt_s: f64,
    },
    /// A parameter outside its valid range; `field` is the params key.
    #[error("sensor `{probe}`: parameter `{field}` = {value}: {reason}")]
    InvalidParam {
        /// Probe name.
        probe: String,
        /// Parameter (serde key) name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks (with the unit where the rule is a range).
        reason: String,
    },
}
