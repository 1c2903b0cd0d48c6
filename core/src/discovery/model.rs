//! The replay model of `discover`: what the nominal model predicts the sensors read for the
//! recorded commands. A reduced, linear-kinematic replay built from the stage's own core blocks
//! ([`super::nominal`]): per actuator a nominal gain (command unit → actuator displacement [m])
//! and optionally one second-order mode, a Jacobian J (actuator displacement per pose
//! coordinate) and a sensor matrix S (sensor reading per pose coordinate), so the quasi-static
//! sensor readings are y = S·J⁻¹·x. Generic over the number of channels (DOF).
//!
//! The model is serialisable: `--stage <params file>` loads it and `--write-params` writes it
//! back with the accepted [`super::effect::Effect`]s, which the simulator then runs.

use serde::{Deserialize, Serialize};

use super::effect::Effect;
use super::DiscoveryError;

/// One actuator (an input channel `cmd:<name>`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// URDF/params name (joint or actuator), e.g. `ppca_1`, `leg3_actuator`, `apa_a`.
    pub name: String,
    /// SI unit of the command channel (`m`, `V`, `Pa`, `A`).
    pub cmd_unit: String,
    /// Nominal displacement per command unit [m per cmd unit].
    pub gain: f64,
    /// Natural frequency of the actuator line's mode [Hz]; 0 = quasi-static (no mode).
    #[serde(default)]
    pub mode_hz: f64,
    /// Damping ratio of that mode [-].
    #[serde(default)]
    pub mode_zeta: f64,
    /// Other units the command may come in, each with its own gain (the DFM's GUI volt of the
    /// paper's experiments, or the coil current the node suite's `actuator_command` carries).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub alt_cmd: Vec<AltCommand>,
    /// Command range the drive passes `[low, high]` [cmd unit] (a DAC's range, an
    /// amplifier's current limit, in command units); `None` = unlimited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
    /// Command resolution of the drive (a DAC's LSB in command units) [cmd unit]; 0 =
    /// continuous.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub quantum: f64,
    /// A current drive's output stage (a VCM amplifier), whose limit acts after its back-EMF
    /// term, inside the line's mode; `None` = a command-path drive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<CurrentDrive>,
}

/// The output stage of a current amplifier driving a line with a mode: its demand less the
/// back-EMF current K_b·ẋ/R_out, clamped at ± its limit. While the limit holds, the back-EMF
/// damping is gone; a clamp of the command would keep it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentDrive {
    /// Symmetric output limit in command units (the current limit over the command's
    /// transconductance) [cmd unit].
    pub limit: f64,
    /// The part of `mode_zeta` that the back-EMF current gives (c_e/(2√(k·m))) [-].
    pub back_emf_zeta: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// An alternative unit of an actuator's command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AltCommand {
    /// SI unit of the command channel.
    pub unit: String,
    /// Nominal displacement per unit of it [m per unit].
    pub gain: f64,
}

/// One sensor (an output channel `meas:<name>`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// URDF/params name, e.g. `probe_1`, `probe4`, `platform_z`.
    pub name: String,
    /// SI unit of the reading (`m` or `rad`).
    pub unit: String,
    /// Noise RMS per sample from the sensor's params [unit]; 0 = estimate from the residual.
    #[serde(default)]
    pub noise_rms: f64,
}

/// The whole replay model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplayModel {
    /// Stage or actuator id (`planar_3dof`, `ppca`, …).
    pub id: String,
    /// Which core blocks the numbers came from and what the replay leaves out.
    #[serde(default)]
    pub description: String,
    /// Actuators, in Jacobian row order.
    pub actuators: Vec<ActuatorSpec>,
    /// Sensors, in sensor-matrix row order.
    pub sensors: Vec<SensorSpec>,
    /// Pose coordinate names (columns of J and S), e.g. `x`, `y`, `theta`.
    pub pose: Vec<String>,
    /// J: actuator displacement per pose coordinate, actuators × pose [m/m, m/rad].
    pub jacobian: Vec<Vec<f64>>,
    /// S: sensor reading per pose coordinate, sensors × pose [m/m, m/rad].
    pub sensor_matrix: Vec<Vec<f64>>,
    /// Per actuator: ∂(row of J)/∂(its geometric parameter) — empty when the model has no
    /// geometry (single actuator). `geometry_error` perturbs J along it.
    #[serde(default)]
    pub geometry_directions: Vec<Vec<f64>>,
    /// What the geometric parameter of `geometry_directions` is, with its unit.
    #[serde(default)]
    pub geometry_parameter: String,
    /// Per sensor: ∂(row of S)/∂(axis angle) [per rad] — empty when the sensors are fused pose
    /// coordinates with no physical axis. `sensor_misalignment` adds it.
    #[serde(default)]
    pub misalignment_rows: Vec<Vec<f64>>,
    /// Per sensor: the reading at zero actuator displacement of the linearised static map,
    /// the affine part y = S·J⁻¹·x + y₀ [sensor unit]; empty = 0 (a map linearised at rest).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sensor_zero: Vec<f64>,
    /// Model extensions the simulator runs (those accepted by an earlier `discover`).
    #[serde(default)]
    pub effects: Vec<Effect>,
    /// A closed-loop axis: the stated controller is re-run from the reference instead of
    /// replaying the recorded command ([`super::closed_loop`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed_loop: Option<super::closed_loop::spec::ClosedLoopSpec>,
}

impl ReplayModel {
    /// Number of actuators.
    pub fn n_act(&self) -> usize {
        self.actuators.len()
    }

    /// Index of an actuator by name.
    pub fn actuator_index(&self, name: &str) -> Option<usize> {
        self.actuators.iter().position(|a| a.name == name)
    }

    /// Index of a sensor by name.
    pub fn sensor_index(&self, name: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.name == name)
    }

    /// Checks the model's own fields: shapes, finiteness, known effect ids with their
    /// parameter counts. The whole check (closed-loop block, every effect's component
    /// resolved by the replay) is [`ReplayModel::validate`], in [`super::model_file`].
    pub fn validate_fields(&self) -> Result<(), DiscoveryError> {
        let bad = |what: String| DiscoveryError::Model {
            model: self.id.clone(),
            what,
        };
        let (na, ns, np) = (self.actuators.len(), self.sensors.len(), self.pose.len());
        if na == 0 || ns == 0 {
            return Err(bad("needs at least one actuator and one sensor".into()));
        }
        let names = |v: Vec<&String>, what: &str| -> Result<(), DiscoveryError> {
            for (i, n) in v.iter().enumerate() {
                if v[..i].contains(n) {
                    return Err(bad(format!("{what} {n} is listed twice")));
                }
            }
            Ok(())
        };
        names(self.actuators.iter().map(|a| &a.name).collect(), "actuator")?;
        names(self.sensors.iter().map(|s| &s.name).collect(), "sensor")?;
        names(self.pose.iter().collect(), "pose coordinate")?;
        if np != na {
            return Err(bad(format!(
                "{np} pose coordinates for {na} actuators (J must be square)"
            )));
        }
        let shape = |m: &Vec<Vec<f64>>, rows: usize, key: &str| -> Result<(), DiscoveryError> {
            if m.len() != rows
                || m.iter()
                    .any(|r| r.len() != np || r.iter().any(|v| !v.is_finite()))
            {
                return Err(bad(format!("{key} must be {rows} × {np} finite numbers")));
            }
            Ok(())
        };
        shape(&self.jacobian, na, "jacobian")?;
        shape(&self.sensor_matrix, ns, "sensor_matrix")?;
        if !(self.sensor_zero.is_empty()
            || (self.sensor_zero.len() == ns && self.sensor_zero.iter().all(|v| v.is_finite())))
        {
            return Err(bad(format!(
                "sensor_zero must be empty or {ns} finite numbers"
            )));
        }
        if !self.geometry_directions.is_empty() {
            shape(&self.geometry_directions, na, "geometry_directions")?;
        }
        if !self.misalignment_rows.is_empty() {
            shape(&self.misalignment_rows, ns, "misalignment_rows")?;
        }
        for a in &self.actuators {
            let finite_ge0 = |v: f64| v.is_finite() && v >= 0.0;
            if !(a.gain.is_finite() && a.gain != 0.0)
                || !finite_ge0(a.mode_hz)
                || !finite_ge0(a.mode_zeta)
                || (a.mode_hz > 0.0 && a.mode_zeta == 0.0)
            {
                return Err(bad(format!(
                    "actuator {}: gain must be finite and non-zero, mode_hz and mode_zeta finite and >= 0 (mode_zeta > 0 with a mode)",
                    a.name
                )));
            }
            if let Some(u) = a
                .alt_cmd
                .iter()
                .find(|u| !(u.gain.is_finite() && u.gain != 0.0))
            {
                return Err(bad(format!(
                    "actuator {}: alt_cmd {}: gain must be finite and non-zero",
                    a.name, u.unit
                )));
            }
            if let Some(d) = &a.drive {
                if !(d.limit > 0.0 && d.limit.is_finite())
                    || !(d.back_emf_zeta >= 0.0 && d.back_emf_zeta <= a.mode_zeta)
                {
                    return Err(bad(format!(
                        "actuator {}: drive: limit must be finite and > 0 [{}], back_emf_zeta in [0, mode_zeta = {}] [-]",
                        a.name, a.cmd_unit, a.mode_zeta
                    )));
                }
            }
        }
        for s in &self.sensors {
            if !(s.noise_rms >= 0.0 && s.noise_rms.is_finite()) {
                return Err(bad(format!("sensor {}: noise_rms must be >= 0", s.name)));
            }
        }
        for (k, e) in self.effects.iter().enumerate() {
            let known = super::effect::EFFECT_IDS
                .iter()
                .chain(&super::closed_loop::spec::AXIS_EFFECT_IDS);
            if !known.clone().any(|id| *id == e.id) {
                return Err(bad(format!(
                    "effects[{k}]: unknown effect id \"{}\"; expected one of {}",
                    super::csv::quote(&e.id),
                    known.copied().collect::<Vec<_>>().join(", ")
                )));
            }
            if e.params.len() != e.form.param_count() {
                return Err(bad(format!(
                    "effects[{k}] ({}): {} parameters where its form takes {}",
                    e.id,
                    e.params.len(),
                    e.form.param_count()
                )));
            }
            if let Some(v) = e.params.iter().find(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "effects[{k}] ({} at {}): parameter {v} is not finite",
                    e.id,
                    super::csv::quote(&e.component)
                )));
            }
        }
        Ok(())
    }
}
