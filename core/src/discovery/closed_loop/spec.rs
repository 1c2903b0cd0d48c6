//! The `closed_loop:` block of a discovery params file as data (what a model file states) and
//! the ids of the effects a closed-loop axis runs: apart from the replay and its checks
//! ([`super`]) so that the model type can hold the block without importing them.

use serde::{Deserialize, Serialize};

/// The axis effect ids, in the order the library offers them.
pub const AXIS_EFFECT_IDS: [&str; 4] = [
    "mass_error",
    "viscous_friction",
    "coulomb_friction",
    "force_offset",
];

/// The stated position controller, ν = k_p·k_v·(q_ref − q) − k_v·q̂̇, evaluated at each sample
/// from the position read at that sample (no computational delay) and held until the next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Position gain k_p [1/s].
    pub kp_per_s: f64,
    /// Velocity gain k_v [command unit per m/s].
    pub kv_per_m_per_s: f64,
    /// FIR taps applied to the position before the backward difference that gives the
    /// velocity estimate: q_f(k) = Σ cᵢ·q(k − i), q̂̇(k) = (q_f(k) − q_f(k − 1))/Δt [-].
    /// `[0.5, 0.5]` is the EMPS controller's (q̂̇(k) = (q(k) − q(k − 2))/(2Δt)).
    pub velocity_filter: Vec<f64>,
}

/// The `closed_loop:` block of a discovery params file: a rigid mass on a force drive under
/// the stated controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosedLoopSpec {
    /// Aux channel of the position reference q_ref (`aux:<name>`) [m].
    pub reference: String,
    /// Aux channel of a known external force on the carriage (`aux:<name>`, added to the drive
    /// force) [N]; a record without it is taken to have none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub external_force: Option<String>,
    /// Aux channel of a known disturbance added to the controller output before the drive
    /// (`aux:<name>`, so inside the recorded command), scaled by `command_disturbance_gain`
    /// [command unit per channel unit]; a record without it is taken to have none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_disturbance: Option<String>,
    /// Command units per unit of the `command_disturbance` channel (default 1).
    #[serde(default = "one")]
    pub command_disturbance_gain: f64,
    /// The sensor that reads the carriage position (`meas:<name>`) [m]. It gives the replay's
    /// initial state; listed among the model's sensors it is also fitted (the command alone
    /// is the DIDIM criterion: the controller law makes the command residual contain the
    /// position residual, so fitting both counts it twice).
    pub position_sensor: String,
    /// Drive force per command unit g_τ [N per command unit].
    pub drive_gain_n_per_cmd: f64,
    /// Nominal moving mass M (carriage, screw and rotor inertia referred to the carriage) [kg].
    pub mass_kg: f64,
    /// The stated controller.
    pub controller: ControllerSpec,
    /// Integration sub-steps per sample of the continuous plant [-] (default 10).
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// Smoothing velocity v_s of the Coulomb candidate F_c·tanh(q̇/v_s) [m/s] (default 1 mm/s).
    #[serde(default = "default_smoothing")]
    pub coulomb_smoothing_m_per_s: f64,
}

fn one() -> f64 {
    1.0
}

fn default_substeps() -> usize {
    10
}

fn default_smoothing() -> f64 {
    1e-3
}
