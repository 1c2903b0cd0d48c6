//! Parameters of the hexapod stage (params/hexapod_6dof.yaml, ROS 2 params-file format,
//! namespace `/hexapod_6dof`). One section per node that will own them:
//! - `stage_sim`: the simulated platform's truth (geometry errors, the influence factors it
//!   really has, valve gain and characteristic errors, gauge/probe/LVDT noise): what the
//!   identification must recover, never read by an estimator;
//! - `hydraulic_valve_driver`: DAC, driver W3, valve gain and W1, relief, the nominal leg;
//! - `controller`: control period T0, the leg-loop design targets, the operating pressure;
//! - `cnc_coarse_axis`: the coarse axis' error model (see [`super::cnc`]);
//! - `fine_feed`: the milling application (circle, feed, distortion, roundness evaluation);
//! - `identification`: the single-leg experiments and the prediction test.
//!
//! Defaults are the values argued in docs/hexapod_6dof.md; `validate` checks each and names
//! the key. The sections are also the ROS parameters of the node set (nodes/src/hexapod); the
//! fields marked "node set" are read only there (clock, watchdog, outer pose loop, workspace).

use serde::{Deserialize, Serialize};

use super::{HexapodError, STAGE_ID};
use crate::actuator::hydraulic_leg::{HydraulicLegParams, PA_PER_BAR};
use crate::params::node_params;

/// `stage_sim`: the truth of the simulated platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StageSimParams {
    /// Seed of every random draw of the simulator (ChaCha8).
    pub seed: u64,
    /// RMS error of each leg-end coordinate of the real platform against Table 1 [m].
    pub geometry_error_rms_m: f64,
    /// Influence factors the real platform has (Eq. 17) [-]: a, b, c, d.
    pub influence: [f64; 4],
    /// Modal damping ratio of the six platform modes [-].
    pub platform_damping_ratio: f64,
    /// RMS relative error of each valve's static gain [-].
    pub valve_gain_error_rms: f64,
    /// RMS relative deviation of each valve's static characteristic from linear [-]: the
    /// pressure a given demand really produces (a smooth, repeatable error, see plant).
    pub valve_nonlinearity_rms: f64,
    /// Pressure period of that deviation [Pa].
    pub valve_nonlinearity_period_pa: f64,
    /// White noise of each leg's pressure gauge, RMS per sample [Pa].
    pub gauge_noise_rms_pa: f64,
    /// White noise of the platform probes, RMS per sample [m].
    pub probe_noise_rms_m: f64,
    /// Measuring range of the platform probes, centred on the rest position [m].
    pub probe_range_m: f64,
    /// Bandwidth of the platform probes (first order) [Hz].
    pub probe_bandwidth_hz: f64,
    /// White noise of the LVDTs, RMS per sample [m].
    pub lvdt_noise_rms_m: f64,
    /// Measuring range of the LVDTs, from −10 % of it [m].
    pub lvdt_range_m: f64,
    /// Bandwidth of the LVDT electronics (Militron), first order [Hz].
    pub lvdt_bandwidth_hz: f64,
    /// Node set, fault case: factor on each valve's coil current between the driver and the
    /// valve [-], in [−1, 1]: 1 wired as designed, −1 the coil leads swapped (a miswired leg
    /// the controller's loop model does not cover), 0 disconnected.
    pub valve_wiring: [f64; 6],
    /// Node set: publish /clock (rosgraph_msgs/Clock) with the simulated time.
    pub publish_clock: bool,
    /// Node set: simulated seconds per wall second [-].
    pub real_time_factor: f64,
}

impl Default for StageSimParams {
    fn default() -> Self {
        StageSimParams {
            seed: 2001,
            geometry_error_rms_m: 0.3e-3,
            influence: [-0.02688, 0.0114, -0.00706, 0.00681],
            platform_damping_ratio: 0.02,
            valve_gain_error_rms: 0.005,
            valve_nonlinearity_rms: 0.003,
            valve_nonlinearity_period_pa: 120.0 * PA_PER_BAR,
            gauge_noise_rms_pa: 0.05 * PA_PER_BAR,
            probe_noise_rms_m: 15e-9,
            probe_range_m: 200e-6,
            probe_bandwidth_hz: 300.0,
            lvdt_noise_rms_m: 10e-9,
            lvdt_range_m: 100e-6,
            lvdt_bandwidth_hz: 300.0,
            valve_wiring: [1.0; 6],
            publish_clock: false,
            real_time_factor: 1.0,
        }
    }
}

/// `hydraulic_valve_driver`: the electrical and hydraulic chain of each leg (nominal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValveDriverParams {
    /// DAC resolution [bit].
    pub dac_bits: u32,
    /// DAC range 0..this [V].
    pub dac_range_v: f64,
    /// Driver transconductance W3 [A/V].
    pub driver_gain_a_per_v: f64,
    /// Valve pressure per coil current [Pa/A].
    pub valve_gain_pa_per_a: f64,
    /// Valve link W1 time constant T1 [s]; 0 = identify from the paper's step (Prony).
    pub valve_t1_s: f64,
    /// Valve link W1 time constant T2 [s]; 0 = identify from the paper's step.
    pub valve_t2_s: f64,
    /// Pressure limit of the pressure-limiting valve [Pa].
    pub relief_pressure_pa: f64,
    /// The nominal leg (the name is set per leg).
    pub leg: HydraulicLegParams,
    /// Node set: periods T0 without a leg reference before the safe state [-].
    pub watchdog_periods: u32,
    /// Node set: safe state, time the last pressure demand is held before the ramp [s].
    pub hold_s: f64,
    /// Node set: safe state, ramp of the pressure demand to 0 Pa [s].
    pub ramp_s: f64,
}

impl Default for ValveDriverParams {
    fn default() -> Self {
        ValveDriverParams {
            dac_bits: 12,
            dac_range_v: 10.0,
            driver_gain_a_per_v: 10.0,
            valve_gain_pa_per_a: 2.5e5,
            valve_t1_s: 0.0,
            valve_t2_s: 0.0,
            relief_pressure_pa: 250.0 * PA_PER_BAR,
            leg: HydraulicLegParams::default(),
            watchdog_periods: 20,
            hold_s: 0.5,
            ramp_s: 2.0,
        }
    }
}

/// `controller`: the PC's leg loops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Control (and simulation) period T0 [s].
    pub sample_time_s: f64,
    /// Gain crossover of each leg loop [rad/s] (paper Fig. 13: ≈ 11).
    pub crossover_rad_s: f64,
    /// Phase margin of each leg loop [deg] (paper Fig. 13: ≈ 50).
    pub phase_margin_deg: f64,
    /// Tracking error |S(jω)| that defines w_max [-].
    pub w_max_tracking_error: f64,
    /// Operating pressure of every leg around which corrections are made [Pa].
    pub bias_pressure_pa: f64,
    /// Pressure kept free at each end of the range for the loops [Pa].
    pub travel_margin_pa: f64,
    /// Node set: integral gain of the outer pose loop on the probes [1/s] (inside it, the leg
    /// loops; well below their 11 rad/s crossover).
    pub pose_gain_per_s: f64,
    /// Node set: periods without a pose after which the controller holds [-].
    pub stale_periods: u32,
    /// Node set: largest accepted translation set-point from home, per axis [m].
    pub max_translation_m: f64,
    /// Node set: largest accepted rotation set-point from home, per axis [rad].
    pub max_rotation_rad: f64,
    /// Node set: add the coarse axis' measured error (topic `coarse_axis`) to the translation
    /// set-point — the fine-feed correction of paper Sec. 7.
    pub coarse_correction: bool,
    /// Node set, limits: node-chain delay of the pose loop the `pose_gain_per_s` check assumes
    /// (controller → kinematics → valve driver … stage_sim → sensor_fusion → controller)
    /// [periods].
    pub assumed_delay_periods: u32,
    /// Node set, limits: gain margin a live `pose_gain_per_s` must keep in the loop model [-].
    pub min_gain_margin: f64,
    /// Node set, limits: slew-rate limit of the reference (x, y, z, roll, pitch, yaw)
    /// [m/s, m/s, m/s, rad/s, rad/s, rad/s].
    pub slew_rate: [f64; 6],
    /// Node set, limits: on-target window per axis [m, m, m, rad, rad, rad].
    pub on_target_window: [f64; 6],
    /// Node set, limits: time inside the window before on target [s].
    pub settle_time_s: f64,
    /// Node set, divergence guard: tracking error per axis that counts as diverging, and how
    /// far the pose may be beyond the workspace box before it trips at once [m, rad].
    pub divergence_error: [f64; 6],
    /// Node set, divergence guard: consecutive periods over it that trip [-].
    pub divergence_periods: u32,
    /// Node set, saturation guard: tracking error that counts while the pose command is
    /// clamped or a leg is (its pressure demand at the end of its range in
    /// `hydraulic_valve_driver`) [m, rad] (following error; the travel margin covers model
    /// error).
    pub saturation_error: [f64; 6],
    /// Node set, saturation guard: consecutive clamped periods over it that trip [-].
    pub saturation_periods: u32,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            sample_time_s: 1e-3,
            crossover_rad_s: 11.0,
            phase_margin_deg: 50.0,
            w_max_tracking_error: 0.5,
            bias_pressure_pa: 125.0 * PA_PER_BAR,
            travel_margin_pa: 15.0 * PA_PER_BAR,
            pose_gain_per_s: 2.0,
            stale_periods: 50,
            max_translation_m: 5e-6,
            max_rotation_rad: 5e-5,
            coarse_correction: false,
            assumed_delay_periods: 10,
            min_gain_margin: 1.2,
            slew_rate: [20e-6, 20e-6, 20e-6, 200e-6, 200e-6, 200e-6],
            on_target_window: [0.1e-6, 0.1e-6, 0.1e-6, 1e-6, 1e-6, 1e-6],
            settle_time_s: 0.05,
            divergence_error: [5e-6, 5e-6, 5e-6, 50e-6, 50e-6, 50e-6],
            divergence_periods: 200,
            saturation_error: [1e-6, 1e-6, 1e-6, 10e-6, 10e-6, 10e-6],
            saturation_periods: 1000,
        }
    }
}

/// `cnc_coarse_axis`: error model of the machine's X, Y, Z feed (each array is [x, y, z]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CncParams {
    /// Seed of the non-repeatable error and the scale noise.
    pub seed: u64,
    /// Cumulative pitch (scale) error of each ball screw [m/m].
    pub pitch_cumulative: [f64; 3],
    /// Amplitude of the cyclic pitch error [m].
    pub cyclic_amplitude_m: [f64; 3],
    /// Lead of each ball screw = period of the cyclic error [m].
    pub screw_lead_m: [f64; 3],
    /// Phase of the cyclic error at position 0 [rad].
    pub cyclic_phase_rad: [f64; 3],
    /// Lost motion at a reversal [m].
    pub backlash_m: [f64; 3],
    /// Position-loop (velocity) gain K_v of each servo [1/s].
    pub kv_per_s: [f64; 3],
    /// Velocity feedforward of the servos, share of the commanded velocity [-] (0 = none:
    /// following error v/K_v; 1 = none left).
    pub velocity_feedforward: f64,
    /// Peak of the friction glitch after a reversal [m].
    pub glitch_amplitude_m: [f64; 3],
    /// Time from the reversal to the glitch's peak [s].
    pub glitch_time_s: [f64; 3],
    /// RMS of the non-repeatable error (vibration, thermal) per axis [m].
    pub non_repeatable_rms_m: f64,
    /// Its correlation time (Ornstein–Uhlenbeck) [s].
    pub non_repeatable_tau_s: f64,
    /// Resolution of the linear scales that measure the table [m].
    pub scale_resolution_m: f64,
    /// White noise of the scale reading, RMS [m].
    pub scale_noise_rms_m: f64,
    /// Delay from the scale reading to the fine stage's controller [s].
    pub latency_s: f64,
    /// Node set: run the fine-feed circle (section `fine_feed`) over and over.
    pub enabled: bool,
    /// Node set: publish every n-th step T0 [-].
    pub publish_every: u32,
}

impl Default for CncParams {
    fn default() -> Self {
        CncParams {
            seed: 17,
            pitch_cumulative: [20e-6, -15e-6, 0.0],
            cyclic_amplitude_m: [3.5e-6, 3.15e-6, 0.0],
            screw_lead_m: [5e-3, 5e-3, 5e-3],
            cyclic_phase_rad: [0.0, 1.0, 0.0],
            backlash_m: [6.5e-6, 5.5e-6, 0.0],
            kv_per_s: [25.0, 30.0, 30.0],
            velocity_feedforward: 0.95,
            glitch_amplitude_m: [5.3e-6, 4.5e-6, 0.0],
            glitch_time_s: [0.05, 0.05, 0.05],
            non_repeatable_rms_m: 0.15e-6,
            non_repeatable_tau_s: 0.5,
            scale_resolution_m: 0.1e-6,
            scale_noise_rms_m: 20e-9,
            latency_s: 4e-3,
            enabled: true,
            publish_every: 10,
        }
    }
}

/// `fine_feed`: the milling application of paper Sec. 7.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FineFeedParams {
    /// Radius R0 of the milled circle [m].
    pub radius_m: f64,
    /// Feed f along the profile [m/s] (600 mm/min = 1e-2 m/s).
    pub feed_m_per_s: f64,
    /// Polar angle where the circle starts [rad].
    pub start_angle_rad: f64,
    /// Revolutions run before the measured one (lets the loops and the backlash settle) [-].
    pub lead_in_revolutions: f64,
    /// Time the legs are held at the operating pressure before the feed starts [s].
    pub warmup_s: f64,
    /// Point of the workpiece that is cut, in the base frame [m].
    pub workpiece_point_m: [f64; 3],
    /// Programmed relative deviation δ of the elliptical distortion [-].
    pub distortion_delta: f64,
    /// Its initial phase φ0 [rad].
    pub distortion_phi0_rad: f64,
    /// Angular cells of the roundness evaluation [-].
    pub roundness_bins: usize,
    /// Gaussian low-pass of the roundness evaluation [UPR].
    pub roundness_cutoff_upr: f64,
    /// Factor on the valve's natural frequency (and the loop crossover) for the "better valve
    /// loop" comparison [-].
    pub better_valve_speedup: f64,
    /// Keep every n-th sample of a run [-].
    pub record_every: usize,
    /// Standard deviation of the zero-phase Gaussian that smooths the learned error map
    /// before it is differentiated for the feedforward [s].
    pub feedforward_smoothing_s: f64,
}

impl Default for FineFeedParams {
    fn default() -> Self {
        FineFeedParams {
            radius_m: 25e-3,
            feed_m_per_s: 600e-3 / 60.0,
            start_angle_rad: -std::f64::consts::FRAC_PI_4,
            lead_in_revolutions: 0.25,
            warmup_s: 20.0,
            workpiece_point_m: [0.0, 0.0, 0.08],
            distortion_delta: 1e-4,
            distortion_phi0_rad: 0.0,
            roundness_bins: 720,
            roundness_cutoff_upr: 50.0,
            better_valve_speedup: 5.0,
            record_every: 10,
            feedforward_smoothing_s: 0.02,
        }
    }
}

/// `identification`: the paper's single-leg experiments (Eqs. 19–22) and prediction test.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationParams {
    /// Highest pressure of the single-leg staircases [Pa] (paper: 250 bar).
    pub max_pressure_pa: f64,
    /// Pressure levels from 0 to the maximum (the staircase goes up and back down) [-].
    pub levels: usize,
    /// Duration of the smooth ramp from one level to the next [s].
    pub ramp_s: f64,
    /// Time each level is held [s].
    pub hold_s: f64,
    /// Averaging time at the end of each hold [s].
    pub average_s: f64,
    /// Pressures of the prediction test (Fig. 16) [Pa].
    pub prediction_pressures_pa: Vec<f64>,
    /// Probes whose reading is below this share of a pattern's largest are left out of the
    /// relative deviation (near-zero readings make it meaningless) [-].
    pub prediction_min_share: f64,
}

impl Default for IdentificationParams {
    fn default() -> Self {
        IdentificationParams {
            max_pressure_pa: 250.0 * PA_PER_BAR,
            levels: 11,
            ramp_s: 2.0,
            hold_s: 1.5,
            average_s: 0.5,
            prediction_pressures_pa: [40.0, 80.0, 120.0, 160.0, 200.0]
                .map(|b| b * PA_PER_BAR)
                .to_vec(),
            prediction_min_share: 0.1,
        }
    }
}

/// All sections.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HexapodParams {
    /// Source name (file) for messages.
    pub source_name: String,
    /// `stage_sim`.
    pub stage_sim: StageSimParams,
    /// `hydraulic_valve_driver`.
    pub valve_driver: ValveDriverParams,
    /// `controller`.
    pub controller: ControllerParams,
    /// `cnc_coarse_axis`.
    pub cnc: CncParams,
    /// `fine_feed`.
    pub fine_feed: FineFeedParams,
    /// `identification`.
    pub identification: IdentificationParams,
}

impl HexapodParams {
    /// Read every section from params-file text (`source_name` appears in errors), validated.
    pub fn load(text: &str, source_name: &str) -> Result<Self, HexapodError> {
        let ns = format!("/{STAGE_ID}");
        let p = HexapodParams {
            source_name: source_name.into(),
            stage_sim: node_params(text, source_name, "stage_sim", &ns)?,
            valve_driver: node_params(text, source_name, "hydraulic_valve_driver", &ns)?,
            controller: node_params(text, source_name, "controller", &ns)?,
            cnc: node_params(text, source_name, "cnc_coarse_axis", &ns)?,
            fine_feed: node_params(text, source_name, "fine_feed", &ns)?,
            identification: node_params(text, source_name, "identification", &ns)?,
        };
        p.validate()?;
        Ok(p)
    }
}
