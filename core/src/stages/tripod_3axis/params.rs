//! Parameters of the tripod stage (params/tripod_3axis.yaml, ROS 2 params-file format,
//! namespace `/tripod_3axis`). One section per node that will own them: `stage_sim` (the
//! simulated mechanics, hysteresis switch, accelerometers), `apa_driver` (the APA 120ML and
//! its amplifier, [`crate::actuator::apa::ApaParams`]), `sensor_fusion`, `controller` and
//! `experiments` (the paper's tests as run by `flexstage reproduce tripod_3axis`).
//!
//! Defaults are the values argued in docs/tripod_3axis.md; `validate` checks every range and
//! names the file, node and key.
//!
//! The sections are also the ROS parameters of the node set (nodes/src/tripod): the fields
//! marked "node set" are read only there (rates, watchdog, workspace), so one file serves
//! `flexstage reproduce` and `flexstage launch`.

use serde::{Deserialize, Serialize};

use super::accelerometer::AccelerometerParams;
use super::reference::NonSmoothPolicy;
use super::{TripodError, STAGE_ID};
use crate::actuator::apa::ApaParams;
use crate::params::node_params;

/// `stage_sim`: the simulated platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StageSimParams {
    /// Seed of all sensor noise (ChaCha8); experiments derive their streams from it.
    pub seed: u64,
    /// Physics substeps per control period [-].
    pub physics_substeps: u32,
    /// Modal damping ratio of the mechanical model (17) with the APAs open-circuited [-].
    /// Default 0: Table 1's damping is entirely the R_e shunt damping (docs).
    pub mechanical_damping_ratio: f64,
    /// Coupling k_5,xy of flexure 5's two bending stiffnesses [N·m/rad] (not in Table 2).
    pub flexure5_coupling_nm_per_rad: f64,
    /// Simulate the APA hysteresis.
    pub hysteresis: bool,
    /// The three platform accelerometers.
    pub accelerometer: AccelerometerParams,
    /// Node set: publication rate of the sensors [Hz] (the physics substeps inside).
    pub rate_hz: f64,
    /// Node set, fault case: factor on each APA's voltage between the amplifier and the APA
    /// [-], in [−1, 1]: 1 wired as designed, −1 the leads swapped (a miswired actuator the
    /// controller's loop model does not cover), 0 disconnected.
    pub apa_wiring: [f64; 3],
    /// Node set: publish /clock (rosgraph_msgs/Clock) with the simulated time.
    pub publish_clock: bool,
    /// Node set: simulated seconds per wall second [-].
    pub real_time_factor: f64,
}

impl Default for StageSimParams {
    fn default() -> Self {
        StageSimParams {
            seed: 1,
            physics_substeps: 2,
            mechanical_damping_ratio: 0.0,
            flexure5_coupling_nm_per_rad: 0.0,
            hysteresis: true,
            accelerometer: AccelerometerParams::default(),
            rate_hz: NODE_RATE_HZ,
            apa_wiring: [1.0; 3],
            publish_clock: false,
            real_time_factor: 1.0,
        }
    }
}

/// `sensor_fusion`: strain gauges + accelerometers → x, ẋ, ẍ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FusionParams {
    /// Complementary observer error bandwidth [Hz].
    pub observer_bandwidth_hz: f64,
    /// Node set: loop rate [Hz].
    pub rate_hz: f64,
}

impl Default for FusionParams {
    fn default() -> Self {
        FusionParams {
            observer_bandwidth_hz: 100.0,
            rate_hz: NODE_RATE_HZ,
        }
    }
}

/// `controller`: flatness feedforward/feedback and the hysteresis compensator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Control sample time δt [s] (DS1103 at 10 kHz).
    pub sample_time_s: f64,
    /// Diagonal of K_fl [1/s]; paper 001 Table 1: −200 thrice.
    pub k_fl_per_s: [f64; 3],
    /// Use the capacitance-based hysteresis compensator (Eqs. 36–40).
    pub hysteresis_compensation: bool,
    /// Corner of the first-order low-pass on the compensation voltage [Hz] (0: none, the
    /// paper's form).
    pub compensator_filter_hz: f64,
    /// Bandwidth of the C³ smoother for sampled references [Hz].
    pub reference_smoother_hz: f64,
    /// Highest frequency a sampled reference may contain to count as C³ [Hz].
    pub reference_max_frequency_hz: f64,
    /// What to do with a sampled reference that is not C³: `reject` or `smooth`.
    pub non_c3_policy: NonSmoothPolicy,
    /// Node set: loop rate [Hz] (the node's δt; `sample_time_s` is the in-process loop's).
    pub rate_hz: f64,
    /// Node set: diagonal of K_fl [1/s] for the node loop. Lower than Table 1's 200: with an
    /// exact model inversion the loop is K_fl·e^{−sτ}/s, and on a shared machine the DDS
    /// chain's delay τ reaches 10–20 ms (phase margin 90° − K_fl·τ: 33° at K_fl = 50, τ = 20 ms).
    pub node_k_fl_per_s: [f64; 3],
    /// Node set: periods without a state estimate after which the controller holds [-].
    pub stale_periods: u32,
    /// Node set: lowest accepted set-point (z, θx, θy) [m, rad, rad].
    pub workspace_min: [f64; 3],
    /// Node set: highest accepted set-point (z, θx, θy) [m, rad, rad].
    pub workspace_max: [f64; 3],
    /// Node set, limits: headroom each APA keeps at both ends of its stroke for a set-point to
    /// count as reachable [m] (free displacement α·C̄·V).
    pub stroke_margin_m: f64,
    /// Node set, limits: node-chain delay the K_fl check assumes [periods].
    pub assumed_delay_periods: u32,
    /// Node set, limits: gain margin live K_fl must keep in the loop model [-].
    pub min_gain_margin: f64,
    /// Node set, limits: slew-rate limit of the reference (z, θx, θy) [m/s, rad/s, rad/s].
    pub slew_rate: [f64; 3],
    /// Node set, limits: on-target window (z, θx, θy) [m, rad, rad].
    pub on_target_window: [f64; 3],
    /// Node set, limits: time inside the window before on target [s].
    pub settle_time_s: f64,
    /// Node set, divergence guard: tracking error that counts as diverging [m, rad, rad].
    pub divergence_error: [f64; 3],
    /// Node set, divergence guard: consecutive periods over it that trip [-].
    pub divergence_periods: u32,
    /// Node set, saturation guard: tracking error that counts while an APA voltage is clamped
    /// by `apa_driver` [m, rad, rad] (following error; the stroke margin covers model error).
    pub saturation_error: [f64; 3],
    /// Node set, saturation guard: consecutive clamped periods over it that trip [-].
    pub saturation_periods: u32,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            sample_time_s: 1e-4,
            k_fl_per_s: [200.0; 3],
            hysteresis_compensation: true,
            compensator_filter_hz: 150.0,
            reference_smoother_hz: 50.0,
            reference_max_frequency_hz: 50.0,
            non_c3_policy: NonSmoothPolicy::Smooth,
            rate_hz: NODE_RATE_HZ,
            node_k_fl_per_s: [25.0; 3],
            stale_periods: 20,
            workspace_min: [-10e-6, -1e-3, -1e-3],
            workspace_max: [80e-6, 1e-3, 1e-3],
            stroke_margin_m: 2e-6,
            assumed_delay_periods: 10,
            min_gain_margin: 1.2,
            slew_rate: [2e-3, 20e-3, 20e-3],
            on_target_window: [0.2e-6, 5e-6, 5e-6],
            settle_time_s: 0.02,
            divergence_error: [20e-6, 0.3e-3, 0.3e-3],
            divergence_periods: 100,
            saturation_error: [2e-6, 30e-6, 30e-6],
            saturation_periods: 200,
        }
    }
}

/// Default rate of the node set [Hz]: the DDS chain cannot carry the in-process 10 kHz on a
/// shared machine. At 1 kHz and with [`ControllerParams::node_k_fl_per_s`] the flatness loop
/// keeps its margin with the chain's delay.
pub const NODE_RATE_HZ: f64 = 1000.0;

/// `apa_driver`: the APA 120ML with its amplifier (`apa`) and the node's watchdog.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApaDriverParams {
    /// The actuator and amplifier.
    pub apa: ApaParams,
    /// Node set: loop rate [Hz].
    pub rate_hz: f64,
    /// Node set: periods without a command before the safe state [-].
    pub watchdog_periods: u32,
    /// Node set: safe state, time the last voltage is held before the ramp [s].
    pub hold_s: f64,
    /// Node set: safe state, ramp of the voltage to 0 V [s].
    pub ramp_s: f64,
}

impl Default for ApaDriverParams {
    fn default() -> Self {
        ApaDriverParams {
            apa: ApaParams::default(),
            rate_hz: NODE_RATE_HZ,
            watchdog_periods: 20,
            hold_s: 0.5,
            ramp_s: 2.0,
        }
    }
}

/// `experiments`: the paper's tests.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentParams {
    /// Pyramid peaks of z, θx, θy (Figs. 12/13) [m, rad, rad].
    pub pyramid_peaks: [f64; 3],
    /// Steps up (and as many down) [-].
    pub pyramid_steps_up: u32,
    /// Pyramid duration [s].
    pub pyramid_duration_s: f64,
    /// tanh slope parameter λ of Eq. 43 [1/s].
    pub pyramid_lambda_per_s: f64,
    /// Time excluded at both ends of a plateau when measuring the static error [s].
    pub plateau_guard_s: f64,
    /// RMS of the random reference of z, θx, θy [m, rad, rad].
    pub tracking_rms: [f64; 3],
    /// Operating point of the random reference [m, rad, rad] (mid-stroke: the APA range is
    /// −20…150 V about rest).
    pub tracking_offset: [f64; 3],
    /// Lowest random component [Hz].
    pub tracking_f_min_hz: f64,
    /// Highest random component [Hz] (Fig. 16 goes to 25 Hz).
    pub tracking_f_max_hz: f64,
    /// Component spacing [Hz].
    pub tracking_f_step_hz: f64,
    /// Shaping low-pass corner [Hz].
    pub tracking_rolloff_hz: f64,
    /// Fade-in [s].
    pub tracking_fade_s: f64,
    /// Time before the error is measured [s].
    pub tracking_settle_s: f64,
    /// Measuring window (whole periods of the grid) [s].
    pub tracking_measure_s: f64,
    /// Seed of the random reference.
    pub tracking_seed: u64,
    /// Frequencies reported in the table [Hz] (must be on the grid).
    pub report_frequencies_hz: Vec<f64>,
    /// Simulated OMA record length [s].
    pub oma_duration_s: f64,
    /// RMS of the random excitation per DOF (F_z, Γx, Γy) [N, N·m, N·m].
    pub oma_excitation_rms: [f64; 3],
    /// Welch segment length (power of two) [samples].
    pub oma_segment: u32,
}

impl Default for ExperimentParams {
    fn default() -> Self {
        ExperimentParams {
            pyramid_peaks: [25e-6, 100e-6, -100e-6],
            pyramid_steps_up: 5,
            pyramid_duration_s: 50.0,
            pyramid_lambda_per_s: 10.0,
            plateau_guard_s: 1.5,
            tracking_rms: [10e-6, 0.0, 0.0],
            tracking_offset: [40e-6, 0.0, 0.0],
            tracking_f_min_hz: 1.0,
            tracking_f_max_hz: 25.0,
            tracking_f_step_hz: 1.0,
            tracking_rolloff_hz: 20.0,
            tracking_fade_s: 1.0,
            tracking_settle_s: 2.0,
            tracking_measure_s: 4.0,
            tracking_seed: 5,
            report_frequencies_hz: vec![2.0, 5.0, 10.0, 15.0, 20.0, 25.0],
            oma_duration_s: 20.0,
            oma_excitation_rms: [1.0, 0.02, 0.02],
            oma_segment: 16384,
        }
    }
}

/// All parameters of the stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TripodParams {
    /// File they came from (for messages).
    pub source_name: String,
    /// `stage_sim`.
    pub stage_sim: StageSimParams,
    /// `apa_driver` (its `apa` subsection; the node's own fields in `apa_driver_node`).
    pub apa_driver: ApaParams,
    /// `apa_driver`, the whole section.
    pub apa_driver_node: ApaDriverParams,
    /// `sensor_fusion`.
    pub sensor_fusion: FusionParams,
    /// `controller`.
    pub controller: ControllerParams,
    /// `experiments`.
    pub experiments: ExperimentParams,
}

impl TripodParams {
    /// Parse the params file text (`source_name` appears in errors) and validate.
    pub fn load(text: &str, source_name: &str) -> Result<Self, TripodError> {
        let ns = format!("/{STAGE_ID}");
        let apa_driver_node: ApaDriverParams = node_params(text, source_name, "apa_driver", &ns)?;
        let p = TripodParams {
            source_name: source_name.into(),
            stage_sim: node_params(text, source_name, "stage_sim", &ns)?,
            apa_driver: apa_driver_node.apa.clone(),
            apa_driver_node,
            sensor_fusion: node_params(text, source_name, "sensor_fusion", &ns)?,
            controller: node_params(text, source_name, "controller", &ns)?,
            experiments: node_params(text, source_name, "experiments", &ns)?,
        };
        p.validate()?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_gives_defaults_and_bad_keys_are_named() {
        let p = TripodParams::load("", "p.yaml").unwrap();
        assert_eq!(p.controller.k_fl_per_s, [200.0; 3]);
        let e = TripodParams::load("controller:\n  ros__parameters: {k_fl: 1}\n", "p.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("p.yaml") && e.contains("controller") && e.contains("k_fl"),
            "{e}"
        );
        let e = TripodParams::load(
            "controller:\n  ros__parameters: {k_fl_per_s: [200, -1, 200]}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("k_fl_per_s") && e.contains("> 0"), "{e}");
        let e = TripodParams::load(
            "apa_driver:\n  ros__parameters: {apa: {voltage_max_v: -5}}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("voltage_max_v"), "{e}");
        let e = TripodParams::load(
            "controller:\n  ros__parameters: {non_c3_policy: ignore}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("non_c3_policy"), "{e}");
    }
}
