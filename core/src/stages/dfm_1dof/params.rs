//! Parameters of the DFM stage (params/dfm_1dof.yaml, ROS 2 params-file format, namespace
//! `/dfm_1dof`). One section per node that will own them: `stage_sim` (mechanics and encoder),
//! `vcm_driver` (DAC, amplifier, VCM), `controller` (sample time, loop delay, ZN rule) and
//! `identification` (the paper's experiments as run by `flexstage reproduce`).
//!
//! Defaults are the values argued in docs/dfm_1dof.md; every value is checked by `validate`.

use serde::{Deserialize, Serialize};

use super::vcm::VcmChain;
use super::{DfmError, STAGE_ID};
use crate::params::node_params;

/// Default loop rate of the DFM node set [Hz] (the paper's DS1104 ran 10 kHz in-process; the
/// DDS node chain runs at 2 kHz).
pub const NODE_RATE_HZ: f64 = 2000.0;

/// `stage_sim`: mechanism damping, encoder, noise seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StageSimParams {
    /// Modal damping ratio of both mechanical modes with the VCM coil open-circuit [-]. The
    /// paper's free decay: δ = 0.218308 → ζ = δ/√(4π² + δ²) = 0.034724.
    pub mechanical_damping_ratio: f64,
    /// Optical encoder resolution (one count) [m].
    pub encoder_resolution: f64,
    /// Seed of the amplifier current noise (ChaCha8).
    pub seed: u64,
    /// Node set only: publication rate of `sensors`/`joint_states` [Hz]; the physics steps at
    /// `controller.sample_time` inside each period.
    pub rate_hz: f64,
    /// Node set only: publish /clock (rosgraph_msgs/Clock) with the simulated time.
    pub publish_clock: bool,
    /// Node set only: simulated seconds per wall second [-].
    pub real_time_factor: f64,
    /// Node set only, an injected effect (0 = none, the paper's stage): Coulomb friction of
    /// a guide or cable drag on the motion head, F·tanh(v/v_s) against its velocity [N].
    pub guide_friction_n: f64,
    /// Node set only: velocity scale v_s of the friction's smooth sign [m/s].
    pub guide_friction_velocity: f64,
}

impl Default for StageSimParams {
    fn default() -> Self {
        StageSimParams {
            mechanical_damping_ratio: 0.034724,
            encoder_resolution: 0.5e-6,
            seed: 3,
            rate_hz: NODE_RATE_HZ,
            publish_clock: false,
            real_time_factor: 1.0,
            guide_friction_n: 0.0,
            guide_friction_velocity: 1.0e-4,
        }
    }
}

/// `vcm_driver`: DS1104 DAC → LCAM linear current amplifier → voice-coil motor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VcmDriverParams {
    /// DAC scaling: output volts per ControlDesk (GUI) volt [V/V]; paper: 1 V → 10 V.
    pub dac_gain: f64,
    /// DAC output range, ± [V].
    pub dac_range: f64,
    /// DAC resolution [bit].
    pub dac_bits: u32,
    /// Amplifier transconductance [A/V]; paper: 2 A/V.
    pub amplifier_gain: f64,
    /// Amplifier output current limit, ± [A].
    pub current_limit: f64,
    /// Amplifier output resistance (finite current-loop gain) [Ω].
    pub output_resistance: f64,
    /// White current noise of the amplifier output, per control sample, rms [A].
    pub current_noise_rms: f64,
    /// VCM force constant K_f [N/A]; paper: 68.9 N/A.
    pub force_constant: f64,
    /// VCM back-EMF constant K_b [V·s/m] (equal to K_f in SI for an ideal VCM).
    pub back_emf_constant: f64,
    /// Node set only: driver loop rate [Hz].
    pub rate_hz: f64,
    /// Node set only: periods without a command before the coil current goes to zero (the
    /// driver's safe state) [-].
    pub watchdog_periods: u32,
}

impl Default for VcmDriverParams {
    fn default() -> Self {
        VcmDriverParams {
            dac_gain: 10.0,
            dac_range: 10.0,
            dac_bits: 16,
            amplifier_gain: 2.0,
            current_limit: 1.0,
            output_resistance: 6845.0,
            current_noise_rms: 1.0e-5,
            force_constant: 68.9,
            back_emf_constant: 68.9,
            rate_hz: NODE_RATE_HZ,
            watchdog_periods: 20,
        }
    }
}

impl VcmDriverParams {
    /// The chain these parameters describe.
    pub fn chain(&self) -> VcmChain {
        VcmChain {
            dac_gain: self.dac_gain,
            dac_range: self.dac_range,
            dac_bits: self.dac_bits,
            amplifier_gain: self.amplifier_gain,
            current_limit: self.current_limit,
            output_resistance: self.output_resistance,
            current_noise_rms: self.current_noise_rms,
            force_constant: self.force_constant,
            back_emf_constant: self.back_emf_constant,
        }
    }
}

/// `controller`: the DS1104 loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Control (and simulation) sample time T_s [s].
    pub sample_time: f64,
    /// Loop delay: a command computed from the sample at t_k is applied at t_{k+d} [samples].
    pub loop_delay_samples: u32,
    /// Derivative filter ratio N: filter time constant T_d/N [-].
    pub derivative_filter_ratio: f64,
    /// Node set only: controller loop rate [Hz] (the node chain runs slower than the
    /// in-process `sample_time` loop; the start-up ZN tuning uses this rate).
    pub rate_hz: f64,
    /// Node set only: loop delay assumed by the start-up ZN tuning [periods] (the DDS hops of
    /// controller → kinematics → driver → stage_sim → fusion).
    pub assumed_delay_periods: u32,
    /// Node set only: proportional gain [N/m]; kp = ki = kd = 0 → Ziegler–Nichols at start-up.
    pub kp: f64,
    /// Node set only: integral gain [N/(m·s)].
    pub ki: f64,
    /// Node set only: derivative gain [N·s/m].
    pub kd: f64,
    /// Node set only: periods without a new pose after which the controller holds [-].
    pub stale_periods: u32,
    /// Node set only, hard limit: set-points with |x| above this are refused; may be lowered
    /// live, never raised above the params file's value [m].
    pub max_offset_m: f64,
    /// Node set only: set-points must leave this much of the ±travel stroke [m].
    pub stroke_margin_m: f64,
    /// Node set only: reference slew-rate limit [m/s].
    pub slew_rate: f64,
    /// Node set only: soft limits, lower [m] (inside ±max_offset_m).
    pub soft_min: f64,
    /// Node set only: soft limits, upper [m].
    pub soft_max: f64,
    /// Node set only: on target once |error| stays within this [m] ...
    pub on_target_window: f64,
    /// ... for this long [s].
    pub settle_time_s: f64,
    /// Node set only, divergence guard: a tracking error above this [m] ...
    pub divergence_error: f64,
    /// ... for this many periods in a row trips to the safe state (coil current zero) [-].
    pub divergence_periods: u32,
    /// Node set only: live gains need this gain margin in the loop model [-].
    pub min_gain_margin: f64,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            sample_time: 1.0e-4,
            loop_delay_samples: 1,
            derivative_filter_ratio: 10.0,
            rate_hz: NODE_RATE_HZ,
            assumed_delay_periods: 3,
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            stale_periods: 20,
            max_offset_m: 10.0e-3,
            stroke_margin_m: 0.25e-3,
            slew_rate: 0.05,
            soft_min: -10.0e-3,
            soft_max: 10.0e-3,
            on_target_window: 2.0e-6,
            settle_time_s: 0.02,
            divergence_error: 3.0e-3,
            divergence_periods: 50,
            min_gain_margin: 1.2,
        }
    }
}

/// `identification`: the paper's experiments as run in-process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationParams {
    /// Table 1 force levels [N].
    pub static_forces: Vec<f64>,
    /// Settling time before each static reading [s].
    pub static_settle_time: f64,
    /// Averaging time of each static reading [s].
    pub static_average_time: f64,
    /// Initial deflection of the motion head for the free decay [m].
    pub decay_initial_deflection: f64,
    /// Recorded duration of the free decay [s].
    pub decay_duration: f64,
    /// Swept-sine force amplitude [N] (the paper's "0.08", read as newtons; docs/dfm_1dof.md).
    pub sweep_force_amplitude: f64,
    /// Lowest sweep frequency [Hz].
    pub sweep_f_min: f64,
    /// Highest sweep frequency [Hz].
    pub sweep_f_max: f64,
    /// Number of log-spaced sweep frequencies [-].
    pub sweep_points: u32,
    /// Extra sweep frequencies within ±10 % of the coarse peak [-].
    pub sweep_refine_points: u32,
    /// Settling time at each sweep frequency before measuring [s].
    pub sweep_settle_time: f64,
    /// Minimum measuring time at each frequency (rounded up to whole periods) [s].
    pub sweep_measure_time: f64,
    /// Setpoint step that starts the Ziegler–Nichols P-loop oscillation [m].
    pub zn_kick: f64,
    /// Observation window of each Ziegler–Nichols trial [s].
    pub zn_window: f64,
    /// Relative width at which the ultimate-gain bisection stops [-].
    pub zn_tolerance: f64,
    /// Fig. 11 scan amplitude [m].
    pub scan_slow_amplitude: f64,
    /// Fig. 11 scan frequency [Hz].
    pub scan_slow_frequency: f64,
    /// Fig. 12 scan amplitude [m].
    pub scan_fast_amplitude: f64,
    /// Fig. 12 scan frequency [Hz].
    pub scan_fast_frequency: f64,
    /// Time before the error is evaluated (start-up transient) [s].
    pub scan_settle_time: f64,
    /// Number of scan periods the error is evaluated over [-].
    pub scan_measure_periods: u32,
}

impl Default for IdentificationParams {
    fn default() -> Self {
        IdentificationParams {
            static_forces: vec![-5.0, -2.5, 2.5, 5.0],
            static_settle_time: 12.0,
            static_average_time: 1.0,
            decay_initial_deflection: 5.0e-3,
            decay_duration: 3.0,
            sweep_force_amplitude: 0.08,
            sweep_f_min: 1.0,
            sweep_f_max: 70.0,
            sweep_points: 30,
            sweep_refine_points: 12,
            sweep_settle_time: 5.0,
            sweep_measure_time: 1.0,
            zn_kick: 5.0e-4,
            zn_window: 1.5,
            zn_tolerance: 1.0e-3,
            scan_slow_amplitude: 500.0e-6,
            scan_slow_frequency: 0.75,
            scan_fast_amplitude: 3000.0e-6,
            scan_fast_frequency: 5.0,
            scan_settle_time: 3.0,
            scan_measure_periods: 3,
        }
    }
}

/// All DFM parameters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DfmParams {
    /// Source name (file) for messages.
    pub source_name: String,
    /// `stage_sim` section.
    pub stage_sim: StageSimParams,
    /// `vcm_driver` section.
    pub vcm_driver: VcmDriverParams,
    /// `controller` section.
    pub controller: ControllerParams,
    /// `identification` section.
    pub identification: IdentificationParams,
}

impl DfmParams {
    /// Read every section from params-file text and validate.
    pub fn load(text: &str, source_name: &str) -> Result<Self, DfmError> {
        let ns = format!("/{STAGE_ID}");
        let p = DfmParams {
            source_name: source_name.into(),
            stage_sim: node_params(text, source_name, "stage_sim", &ns)?,
            vcm_driver: node_params(text, source_name, "vcm_driver", &ns)?,
            controller: node_params(text, source_name, "controller", &ns)?,
            identification: node_params(text, source_name, "identification", &ns)?,
        };
        p.validate()?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_gives_validated_defaults() {
        let p = DfmParams::load("", "p.yaml").unwrap();
        assert_eq!(p.vcm_driver.force_constant, 68.9);
        assert_eq!(p.controller.loop_delay_samples, 1);
    }

    #[test]
    fn unknown_key_and_bad_range_name_file_node_and_key() {
        let e = DfmParams::load(
            "vcm_driver:\n  ros__parameters: {curent_limit: 2.0}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("p.yaml") && e.contains("vcm_driver") && e.contains("curent_limit"),
            "{e}"
        );
        let e = DfmParams::load(
            "vcm_driver:\n  ros__parameters: {current_limit: -1.0}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("p.yaml") && e.contains("vcm_driver") && e.contains("current_limit"),
            "{e}"
        );
        let e = DfmParams::load(
            "/dfm_1dof/controller:\n  ros__parameters: {sample_time: 0.5}\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("sample_time"), "{e}");
    }
}
