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
pub mod spec;
pub mod stepwise;
pub mod validation;

pub use spec::{ClosedLoopSpec, ControllerSpec};

use super::model::ReplayModel;
use super::DiscoveryError;
use crate::timeseries::{ChannelKind, TimeSeries};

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
