//! Everything needed to run the planar stage, assembled from its URDF and params file:
//! the elastic model, the springs of Eqs. 4–6, the DLM-compensated kinematics, the plant
//! configuration and the controller settings.

use serde::{Deserialize, Serialize};

use super::calibration::targets;
use super::circle_run::{CircleConfig, LoopMode};
use super::dlm::SeriesSprings;
use super::kinematics::{Compensation, Kinematics};
use super::levers::{chain_losses, input_stiffness, ChainLosses};
use super::model::{PlanarError, PlanarModel};
use super::plant::{PlanarPlant, PlantConfig};
use super::static_calibration::{measure_gain, StaticCalibration};
use crate::actuator::ppca::PpcaParams;
use crate::control::pid::PidGains;
use crate::control::servo_filter::{ServoFilterParams, ServoFilters};
use crate::params::{node_params, ParamsError};
use crate::rules::Section;
use crate::sensor::capacitive::CapacitiveParams;

/// `stage_sim` parameters of params/planar_3dof.yaml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StageSimParams {
    /// External preload stiffness k_pr [N/m] (calibrated to Table 5's 1st DLM).
    pub k_pr: f64,
    /// Modal damping ratio [-].
    pub modal_damping: f64,
    /// Thermal drift random-walk density [m/√s].
    pub thermal_drift_m_per_sqrt_s: f64,
    /// Physics steps per control period [-].
    pub substeps: usize,
    /// Noise seed.
    pub seed: u64,
    /// Node suite: publish /clock (rosgraph_msgs/Clock) with the simulated time; the node
    /// graph then runs in lockstep with `stage_sim` (nodes/src/lockstep.rs).
    pub publish_clock: bool,
    /// Node suite: simulated seconds per wall second of `stage_sim` [-] (a cap in lockstep).
    pub real_time_factor: f64,
    /// PPCA (P-841.30) model.
    pub ppca: PpcaParams,
    /// Capacitive probe (D-E20.200) model.
    pub probe: CapacitiveParams,
}

impl Default for StageSimParams {
    fn default() -> Self {
        StageSimParams {
            k_pr: 43.196e6,
            modal_damping: 0.02,
            thermal_drift_m_per_sqrt_s: 7e-9,
            substeps: 10,
            seed: 1,
            publish_clock: false,
            real_time_factor: 1.0,
            ppca: PpcaParams::default(),
            probe: CapacitiveParams::default(),
        }
    }
}

/// `controller` parameters of params/planar_3dof.yaml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Proportional gain [m/m].
    pub kp: f64,
    /// Integral gain [1/s].
    pub ki: f64,
    /// Derivative gain [s].
    pub kd: f64,
    /// Derivative low-pass cut-off [Hz].
    pub derivative_filter_hz: f64,
    /// Output low-pass cut-off [Hz].
    pub output_lowpass_hz: f64,
    /// Control rate [Hz].
    pub rate_hz: f64,
    /// Loop of the `controller` node: "closed" (PID on the probes) or "semi_closed" (the
    /// set-point goes straight to the DLM compensator).
    pub mode: String,
    /// Periods without a new pose after which the controller holds [-].
    pub stale_periods: u32,
    /// Largest accepted set-point translation from home [m].
    pub max_offset_m: f64,
    /// Largest accepted set-point rotation from home [rad].
    pub max_rotation_rad: f64,
    /// Slew-rate limit of the reference per axis: x, y [m/s], θ [rad/s].
    pub slew_rate: Vec<f64>,
    /// Soft limits per axis, lower: x, y [m], θ [rad] (inside ±max_offset_m, ±max_rotation_rad).
    pub soft_min: Vec<f64>,
    /// Soft limits per axis, upper: x, y [m], θ [rad].
    pub soft_max: Vec<f64>,
    /// On-target window per axis: x, y [m], θ [rad].
    pub on_target_window: Vec<f64>,
    /// Time inside the window before an axis is on target [s].
    pub settle_time_s: f64,
    /// Divergence guard: tracking error per axis that counts as diverging: x, y [m], θ [rad].
    pub divergence_error: Vec<f64>,
    /// Divergence guard: consecutive periods over the bound that trip [-].
    pub divergence_periods: u32,
    /// Smallest gain margin a live gain set must leave in the loop model [-].
    pub min_gain_margin: f64,
    /// Transport delay of the node chain in the loop model [periods].
    pub model_delay_periods: u32,
    /// Stroke kept free at each end of every PPCA for the loop to correct with [m].
    pub stroke_margin_m: f64,
    /// The task command is clamped to |xy| ≤ max_offset_m − command_margin_m: room for the
    /// gain error of the task command → pose map and transient overshoot [m].
    pub command_margin_m: f64,
    /// Servo filters on x, y, θ (notches on the output, low-pass on the pose); off by default.
    pub servo: ServoFilterParams,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            kp: 1.2,
            ki: 100.0,
            kd: 0.005,
            derivative_filter_hz: 30.0,
            output_lowpass_hz: 40.0,
            rate_hz: 1240.0,
            mode: "closed".into(),
            stale_periods: 25,
            max_offset_m: 90e-6,
            max_rotation_rad: 3.0e-3,
            slew_rate: vec![1.0e-3, 1.0e-3, 0.05],
            soft_min: vec![-90e-6, -90e-6, -3.0e-3],
            soft_max: vec![90e-6, 90e-6, 3.0e-3],
            on_target_window: vec![0.2e-6, 0.2e-6, 10e-6],
            settle_time_s: 0.02,
            divergence_error: vec![30e-6, 30e-6, 1.0e-3],
            divergence_periods: 25,
            min_gain_margin: 1.2,
            model_delay_periods: 2,
            stroke_margin_m: 0.5e-6,
            command_margin_m: 5.0e-6,
            servo: ServoFilterParams::default(),
        }
    }
}

impl ControllerParams {
    /// The servo filters these parameters ask for (None when all are off).
    pub fn servo_filters(&self) -> Result<Option<ServoFilters>, String> {
        let f = ServoFilters::new(&self.servo, 3, self.rate_hz)
            .map_err(|e| format!("controller parameter servo: {e}"))?;
        Ok(f.is_active().then_some(f))
    }
}

/// The assembled stage.
#[derive(Debug, Clone)]
pub struct PlanarSetup {
    /// Elastic model.
    pub model: PlanarModel,
    /// k_PPCA, k_pr, k_k (k_k from the FE model).
    pub springs: SeriesSprings,
    /// Lever losses of chain 1 (all chains are alike by symmetry).
    pub losses: ChainLosses,
    /// DLM-compensated kinematics.
    pub kin: Kinematics,
    /// Plant parameters.
    pub sim: StageSimParams,
    /// Controller parameters.
    pub controller: ControllerParams,
}

fn params_err(e: ParamsError) -> PlanarError {
    PlanarError::Invalid(e.to_string())
}

/// Noise seed of the workspace-test calibration the node suite runs at start-up (stage_sim's
/// home pose, the controller's G) and the discovery replay model reuses.
pub const CALIBRATION_SEED: u64 = 12_345;

impl PlanarSetup {
    /// Build from URDF and params texts (sources name the files in errors).
    pub fn load(
        urdf: &str,
        urdf_source: &str,
        params: &str,
        params_source: &str,
    ) -> Result<Self, PlanarError> {
        let model = PlanarModel::from_urdf_text(urdf, urdf_source)?;
        let sim: StageSimParams =
            node_params(params, params_source, "stage_sim", "/planar_3dof").map_err(params_err)?;
        let controller: ControllerParams =
            node_params(params, params_source, "controller", "/planar_3dof").map_err(params_err)?;
        controller.validate_in(&Section::new(params_source, "controller"))?;
        sim.ppca
            .validate()
            .map_err(|e| PlanarError::Invalid(format!("{params_source}: {e}")))?;
        sim.probe
            .validate()
            .map_err(|e| PlanarError::Invalid(format!("{params_source}: {e}")))?;
        sim.validate_in(&Section::new(params_source, "stage_sim"))?;
        Self::from_parts(model, sim, controller)
    }

    /// Build from an already-built model.
    pub fn from_parts(
        model: PlanarModel,
        sim: StageSimParams,
        controller: ControllerParams,
    ) -> Result<Self, PlanarError> {
        let k_k = input_stiffness(&model, 0)?;
        let springs = SeriesSprings {
            k_ppca: sim.ppca.stiffness_n_per_m,
            k_pr: sim.k_pr,
            k_k,
        };
        let losses = chain_losses(&model, 0, 5e-6)?;
        let comp = Compensation {
            port_transmission: springs.transmission(),
            r_l1: losses.lever1.r_l(),
            r_l2: losses.lever2.r_l(),
        };
        let kin = Kinematics::from_model(&model, comp)?;
        Ok(PlanarSetup {
            model,
            springs,
            losses,
            kin,
            sim,
            controller,
        })
    }

    /// The embedded default (the shipped URDF and params, compiled in).
    pub fn embedded() -> Result<Self, PlanarError> {
        let (u, p) = (super::URDF, super::PARAMS);
        Self::load(u.text, u.path, p.text, p.path)
    }

    /// Plant configuration with noise seed `seed`.
    pub fn plant_config(&self, seed: u64) -> PlantConfig {
        PlantConfig {
            ppca: self.sim.ppca.clone(),
            probe: self.sim.probe.clone(),
            k_pr: self.sim.k_pr,
            modal_damping: self.sim.modal_damping,
            thermal_drift_m_per_sqrt_s: self.sim.thermal_drift_m_per_sqrt_s,
            physics_dt: 1.0 / (self.controller.rate_hz * self.sim.substeps as f64),
            seed,
        }
    }

    /// A fresh plant.
    pub fn plant(&self, seed: u64) -> Result<PlanarPlant, PlanarError> {
        PlanarPlant::new(&self.model, self.springs.k_k, &self.plant_config(seed))
    }

    /// The workspace-test calibration on a plant with seed `seed` (PPCA steps of 2 µm about
    /// half stroke), as the semi-closed loop needs it.
    pub fn calibrate(&self, seed: u64) -> Result<StaticCalibration, PlanarError> {
        let mut p = self.plant(seed)?;
        let half = [self.sim.ppca.closed_loop_stroke_m / 2.0; 3];
        p.zero_probes_at(self.kin.forward(half)?);
        measure_gain(
            &mut p,
            half,
            2e-6,
            1.0 / self.controller.rate_hz,
            self.sim.substeps,
        )
    }

    /// Circle settings for `mode` at `speed` [m/s] with this setup's controller.
    pub fn circle_config(
        &self,
        mode: LoopMode,
        speed: f64,
        calibration: Option<StaticCalibration>,
    ) -> CircleConfig {
        let mut c = CircleConfig::paper(mode, speed);
        c.control_rate_hz = self.controller.rate_hz;
        c.substeps = self.sim.substeps;
        c.pid = PidGains {
            kp: self.controller.kp,
            ki: self.controller.ki,
            kd: self.controller.kd,
            derivative_filter_s: 1.0
                / (2.0 * std::f64::consts::PI * self.controller.derivative_filter_hz),
        };
        c.output_lowpass_hz = self.controller.output_lowpass_hz;
        c.stroke = self.sim.ppca.closed_loop_stroke_m;
        c.calibration = calibration;
        c
    }

    /// The paper's k_PPCA (for reports).
    pub fn paper_k_ppca() -> f64 {
        targets::K_PPCA
    }
}

/// The shipped URDF (the stage descriptor's, [`super::URDF`]).
pub const EMBEDDED_URDF: &str = super::URDF.text;
/// The shipped params (the stage descriptor's, [`super::PARAMS`]).
pub const EMBEDDED_PARAMS: &str = super::PARAMS.text;
