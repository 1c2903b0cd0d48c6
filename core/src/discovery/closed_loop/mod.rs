//! Closed-loop replay of a position-controlled axis (issue 13, part 5): a record taken in
//! closed loop cannot be replayed open loop from its command (a rigid mass integrates any
//! model error into an unbounded position drift), so the stated controller is re-run from the
//! recorded reference and the model predicts both the position and the controller's output.
//! This is the closed-loop output-error method of Gautier, Janot & Vandanjon ("DIDIM", IEEE
//! TCST 21(2), 2013): the residual on the command is the most informative one, because the
//! loop keeps the position error small whatever the friction, and the controller turns every
//! force the model leaves out into a command.
//!
//! The model file keeps the generic layout of [`super::model::ReplayModel`] (one actuator, a
//! 1 × 1 Jacobian, the sensors) and adds a `closed_loop:` block ([`ClosedLoopSpec`]). Channel
//! conventions of a closed-loop model:
//! - the sensor named like the actuator is the controller output, read from `cmd:<actuator>`
//!   (the recorded command is a measured output here, not an input);
//! - the loop's inputs (the reference `aux:<reference>` [m] and an optional known external
//!   force `aux:<external_force>` [N] and a known disturbance `aux:<command_disturbance>`
//!   added to the controller output, each zero when the record has none) are carried in
//!   [`super::simulate::Signals::cmd`] after the actuators' rows, in that order, followed by
//!   the measured position, whose first two samples give the replay's initial state.

pub mod axis;
pub mod effects;
pub mod stepwise;
pub mod validation;

use serde::{Deserialize, Serialize};

use super::model::ReplayModel;
use super::DiscoveryError;
use crate::timeseries::{ChannelKind, TimeSeries};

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

impl ClosedLoopSpec {
    /// Checks the block against its model: one actuator, the position sensor and the command
    /// sensor present, finite positive gains and mass, and only axis effects.
    pub fn validate(&self, model: &ReplayModel) -> Result<(), DiscoveryError> {
        let bad = |what: String| DiscoveryError::Model {
            model: model.id.clone(),
            what: format!("closed_loop: {what}"),
        };
        if model.n_act() != 1 {
            return Err(bad(format!(
                "{} actuators; a closed-loop axis drives exactly one",
                model.n_act()
            )));
        }
        let act = &model.actuators[0].name;
        if let Some(s) = model
            .sensors
            .iter()
            .find(|s| s.name != *act && s.name != self.position_sensor)
        {
            return Err(bad(format!(
                "sensor {}: a closed-loop axis predicts only its position sensor ({}) and its command ({act})",
                s.name, self.position_sensor
            )));
        }
        if model.sensor_index(act).is_none() {
            return Err(bad(format!(
                "no sensor named like the actuator ({act}): the controller output cmd:{act} must be listed as a sensor"
            )));
        }
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let c = &self.controller;
        if !self.command_disturbance_gain.is_finite() {
            return Err(bad("command_disturbance_gain must be finite".into()));
        }
        if !(pos(self.drive_gain_n_per_cmd) && pos(self.mass_kg))
            || !(pos(c.kp_per_s) && pos(c.kv_per_m_per_s))
            || !pos(self.coulomb_smoothing_m_per_s)
        {
            return Err(bad("drive_gain_n_per_cmd, mass_kg, kp_per_s, kv_per_m_per_s and coulomb_smoothing_m_per_s must be finite and > 0".into()));
        }
        if c.velocity_filter.is_empty()
            || c.velocity_filter.len() > 16
            || c.velocity_filter.iter().any(|v| !v.is_finite())
        {
            return Err(bad(
                "controller.velocity_filter must be 1 to 16 finite taps".into(),
            ));
        }
        if !(1..=1000).contains(&self.substeps) {
            return Err(bad(format!("substeps {} not in 1..=1000", self.substeps)));
        }
        for e in &model.effects {
            if !effects::is_axis_form(&e.form) || !e.params.iter().all(|v| v.is_finite()) {
                return Err(bad(format!(
                    "effect {} at {}: a closed-loop axis runs only {} with finite parameters",
                    e.id,
                    e.component,
                    effects::AXIS_EFFECT_IDS.join(", ")
                )));
            }
        }
        Ok(())
    }

    /// The loop's input rows for [`super::simulate::Signals::cmd`]: the reference [m], the
    /// external force [N] and the command disturbance [command unit] (zeros when the record
    /// has no such channel), then the measured position [m] (initial state only).
    pub fn loop_inputs(&self, ts: &TimeSeries) -> Result<Vec<Vec<f64>>, DiscoveryError> {
        let aux = |name: &str, unit: &str| -> Result<Option<Vec<f64>>, DiscoveryError> {
            match ts.get(ChannelKind::Aux, name) {
                None => Ok(None),
                Some(c) if c.unit == unit => Ok(Some(c.values.clone())),
                Some(c) => Err(DiscoveryError::Data(format!(
                    "channel aux:{name}: unit {} where the closed loop expects {unit}",
                    c.unit
                ))),
            }
        };
        let reference = aux(&self.reference, "m")?.ok_or_else(|| {
            DiscoveryError::Data(format!(
                "channel aux:{} missing (the closed-loop replay runs from the reference)",
                self.reference
            ))
        })?;
        let force = match &self.external_force {
            Some(name) => aux(name, "N")?,
            None => None,
        }
        .unwrap_or_else(|| vec![0.0; ts.len()]);
        // The disturbance channel keeps the unit it was recorded in; the gain converts it.
        let disturbance = self
            .command_disturbance
            .as_ref()
            .and_then(|name| ts.get(ChannelKind::Aux, name))
            .map_or_else(
                || vec![0.0; ts.len()],
                |c| {
                    c.values
                        .iter()
                        .map(|v| v * self.command_disturbance_gain)
                        .collect()
                },
            );
        // The measured position, of which the replay uses only the first two samples: the
        // initial state of an output-error replay is the record's.
        let position = ts
            .get(ChannelKind::Measurement, &self.position_sensor)
            .map(|c| c.values.clone())
            .ok_or_else(|| {
                DiscoveryError::Data(format!(
                    "channel meas:{} missing (the closed loop's position sensor)",
                    self.position_sensor
                ))
            })?;
        Ok(vec![reference, force, disturbance, position])
    }
}

/// Which kind of channel a sensor of `model` is read from: the controller output of a
/// closed-loop model is the recorded command `cmd:<actuator>`, every other sensor `meas:`.
pub fn sensor_channel_kind(model: &ReplayModel, sensor: &str) -> ChannelKind {
    match &model.closed_loop {
        Some(_) if model.actuator_index(sensor).is_some() => ChannelKind::Command,
        _ => ChannelKind::Measurement,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeseries::Channel;

    const NOMINAL: &str = include_str!("../../../../data/emps/emps_nominal.yaml");

    fn model() -> ReplayModel {
        ReplayModel::from_yaml(NOMINAL, "emps_nominal.yaml").unwrap()
    }

    fn refused(m: &ReplayModel, what: &str) {
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }

    #[test]
    fn bad_closed_loop_models_are_refused_naming_the_place() {
        let mut m = model();
        m.closed_loop.as_mut().unwrap().mass_kg = f64::NAN;
        refused(&m, "mass_kg");
        let mut m = model();
        m.sensors[0].name = "motor".into();
        refused(&m, "sensor motor: a closed-loop axis predicts only");
        let mut m = model();
        (m.sensors[0].name, m.sensors[0].unit) = ("encoder".into(), "m".into());
        refused(&m, "no sensor named like the actuator (drive)");
        let mut m = model();
        m.sensors.push(m.sensors[0].clone());
        m.sensors[1].name = "probe".into();
        m.sensor_matrix.push(vec![0.0]);
        refused(&m, "sensor probe");
        let mut m = model();
        m.effects.push(crate::discovery::effect::Effect::new(
            "delay",
            "drive",
            crate::discovery::effect::Form::Delay,
            vec![1e-3],
        ));
        refused(&m, "effect delay at drive");
        let mut m = model();
        m.closed_loop
            .as_mut()
            .unwrap()
            .controller
            .velocity_filter
            .clear();
        refused(&m, "velocity_filter");
        let mut m = model();
        m.closed_loop.as_mut().unwrap().substeps = 0;
        refused(&m, "substeps 0");
    }

    #[test]
    fn a_record_without_the_reference_is_refused_naming_the_channel() {
        let m = model();
        let n = 100;
        let ch = |kind, name: &str, unit: &str| Channel {
            kind,
            name: name.into(),
            unit: unit.into(),
            values: vec![0.0; n],
        };
        let ts = TimeSeries {
            time: (0..n).map(|k| k as f64 * 1e-3).collect(),
            channels: vec![
                ch(ChannelKind::Command, "drive", "V"),
                ch(ChannelKind::Measurement, "encoder", "m"),
            ],
        };
        let e = crate::discovery::data::Prepared::new(&m, &ts, (0.0, 0.6))
            .unwrap_err()
            .to_string();
        assert!(e.contains("aux:reference missing"), "{e}");
        let mut ts = ts;
        ts.channels.push(ch(ChannelKind::Aux, "reference", "V"));
        let e = crate::discovery::data::Prepared::new(&m, &ts, (0.0, 0.6))
            .unwrap_err()
            .to_string();
        assert!(e.contains("aux:reference: unit V"), "{e}");
    }
}
