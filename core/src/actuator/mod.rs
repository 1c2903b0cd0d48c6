//! Actuator models: the signal chain from a command to the actuator's own output (displacement
//! or force), without the mechanism it drives. The mechanism model takes that output and the
//! actuator's stiffness and resolves the load (e.g. paper 000 Eq. 4 for the PPCA).

pub mod apa;
pub mod hydraulic_leg;
pub mod ppca;

pub use ppca::{Ppca, PpcaOutput, PpcaParams};

use thiserror::Error;

/// Errors of the actuator models.
#[derive(Debug, Error, PartialEq)]
pub enum ActuatorError {
    /// A parameter outside its valid range; `field` is the params key.
    #[error("{actuator} parameter `{field}` = {value}: {reason}")]
    InvalidParam {
        /// Actuator model, e.g. "PPCA P-841.30".
        actuator: &'static str,
        /// Parameter (serde key) name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks (with the unit where the rule is a range).
        reason: String,
    },
    /// The hysteresis model could not be built from the parameters.
    #[error("{actuator} hysteresis model: {source}")]
    Hysteresis {
        /// Actuator model.
        actuator: &'static str,
        /// Underlying error.
        source: crate::hysteresis::HysteresisError,
    },
    /// The creep model could not be built from the parameters.
    #[error("{actuator} creep model: {source}")]
    Creep {
        /// Actuator model.
        actuator: &'static str,
        /// Underlying error.
        source: crate::creep::CreepError,
    },
}
