//! The ranges of the hexapod's parameters, one function per node section, in the shared
//! [`crate::rules`]; the error names the file, node and key.

use super::params::{
    CncParams, ControllerParams, FineFeedParams, HexapodParams, IdentificationParams,
    StageSimParams, ValveDriverParams,
};
use super::HexapodError;
use crate::limits::hexapod::AXIS_NAMES;
use crate::limits::settings::check_saturation;
use crate::rules::{BadParam, Rule, Section};

impl HexapodParams {
    /// Check every value; the error names the file, node and key.
    pub fn validate(&self) -> Result<(), HexapodError> {
        let f = self.source_name.as_str();
        let v = &self.valve_driver;
        self.stage_sim.validate(&Section::new(f, "stage_sim"))?;
        v.validate(&Section::new(f, "hydraulic_valve_driver"))?;
        v.leg.validate()?;
        Section::new(f, "hydraulic_valve_driver").require(
            v.relief_pressure_pa <= v.leg.pressure_max_pa,
            "relief_pressure_pa",
            v.relief_pressure_pa,
            "must not exceed the leg's pressure_max_pa (the valve protects the leg)",
        )?;
        self.controller
            .validate(&Section::new(f, "controller"), v.relief_pressure_pa)?;
        self.cnc.validate(&Section::new(f, "cnc_coarse_axis"))?;
        self.fine_feed.validate(&Section::new(f, "fine_feed"))?;
        self.identification
            .validate(&Section::new(f, "identification"), v.relief_pressure_pa)?;
        self.validate_node()
    }

    /// The node-set fields' ranges; the error names the file, node and key.
    pub fn validate_node(&self) -> Result<(), HexapodError> {
        let f = self.source_name.as_str();
        Section::new(f, "stage_sim").check(
            "real_time_factor",
            self.stage_sim.real_time_factor,
            Rule::above_up_to(0.0, 100.0),
            "",
        )?;
        let v = &self.valve_driver;
        let n = Section::new(f, "hydraulic_valve_driver");
        n.require(v.watchdog_periods > 0, "watchdog_periods", 0, "must be ≥ 1")?;
        n.check("hold_s", v.hold_s, Rule::NonNegative, "s")?;
        n.check("ramp_s", v.ramp_s, Rule::Positive, "s")?;
        let c = &self.controller;
        let n = Section::new(f, "controller");
        n.require(
            Rule::from_below(0.0, c.crossover_rad_s).holds(c.pose_gain_per_s),
            "pose_gain_per_s",
            c.pose_gain_per_s,
            "must be ≥ 0 and below the leg-loop crossover_rad_s",
        )?;
        n.require(c.stale_periods > 0, "stale_periods", 0, "must be ≥ 1")?;
        n.check(
            "max_translation_m",
            c.max_translation_m,
            Rule::Positive,
            "m",
        )?;
        n.check(
            "max_rotation_rad",
            c.max_rotation_rad,
            Rule::Positive,
            "rad",
        )?;
        c.validate_limits(&n)?;
        Section::new(f, "cnc_coarse_axis").require(
            self.cnc.publish_every > 0,
            "publish_every",
            0,
            "must be ≥ 1",
        )?;
        Ok(())
    }
}

impl StageSimParams {
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let s = self;
        for (i, w) in s.valve_wiring.iter().enumerate() {
            n.check(
                &format!("valve_wiring[{i}]"),
                *w,
                Rule::closed(-1.0, 1.0),
                "",
            )?;
        }
        n.check_all(
            Rule::Positive,
            "m",
            &[
                ("probe_range_m", s.probe_range_m),
                ("lvdt_range_m", s.lvdt_range_m),
            ],
        )?;
        n.check_all(
            Rule::Positive,
            "Hz",
            &[
                ("probe_bandwidth_hz", s.probe_bandwidth_hz),
                ("lvdt_bandwidth_hz", s.lvdt_bandwidth_hz),
            ],
        )?;
        n.check(
            "valve_nonlinearity_period_pa",
            s.valve_nonlinearity_period_pa,
            Rule::Positive,
            "Pa",
        )?;
        n.check(
            "gauge_noise_rms_pa",
            s.gauge_noise_rms_pa,
            Rule::NonNegative,
            "Pa",
        )?;
        n.check_all(
            Rule::NonNegative,
            "m",
            &[
                ("geometry_error_rms_m", s.geometry_error_rms_m),
                ("probe_noise_rms_m", s.probe_noise_rms_m),
                ("lvdt_noise_rms_m", s.lvdt_noise_rms_m),
            ],
        )?;
        n.check(
            "platform_damping_ratio",
            s.platform_damping_ratio,
            Rule::from_below(0.0, 1.0),
            "",
        )?;
        n.check_all(
            Rule::NonNegative,
            "",
            &[
                ("valve_gain_error_rms", s.valve_gain_error_rms),
                ("valve_nonlinearity_rms", s.valve_nonlinearity_rms),
            ],
        )?;
        n.require(
            s.influence.iter().all(|v| Rule::open(-0.2, 0.2).holds(*v)),
            "influence",
            format!("{:?}", s.influence),
            "each factor must be finite with |k| < 0.2 (the FE gives < 0.03)",
        )
    }
}

impl ValveDriverParams {
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let v = self;
        n.check("dac_range_v", v.dac_range_v, Rule::Positive, "V")?;
        n.check(
            "driver_gain_a_per_v",
            v.driver_gain_a_per_v,
            Rule::Positive,
            "A/V",
        )?;
        n.check(
            "valve_gain_pa_per_a",
            v.valve_gain_pa_per_a,
            Rule::Positive,
            "Pa/A",
        )?;
        n.check(
            "relief_pressure_pa",
            v.relief_pressure_pa,
            Rule::Positive,
            "Pa",
        )?;
        n.check("valve_t1_s", v.valve_t1_s, Rule::NonNegative, "s")?;
        n.check("valve_t2_s", v.valve_t2_s, Rule::NonNegative, "s")?;
        n.require(
            (v.valve_t1_s == 0.0) == (v.valve_t2_s == 0.0),
            "valve_t1_s/valve_t2_s",
            format!("{}/{}", v.valve_t1_s, v.valve_t2_s),
            "give both or neither (0 = identify from the paper's step)",
        )?;
        n.check(
            "dac_bits",
            v.dac_bits.into(),
            Rule::closed(1.0, 24.0),
            "bit",
        )
    }
}

impl ControllerParams {
    /// `relief_pa` [Pa] bounds the operating pressure.
    fn validate(&self, n: &Section, relief_pa: f64) -> Result<(), BadParam> {
        let c = self;
        n.check(
            "sample_time_s",
            c.sample_time_s,
            Rule::above_up_to(0.0, 0.02),
            "s (≪ 1/11 s)",
        )?;
        n.check(
            "crossover_rad_s",
            c.crossover_rad_s,
            Rule::Positive,
            "rad/s",
        )?;
        n.check(
            "phase_margin_deg",
            c.phase_margin_deg,
            Rule::open(0.0, 90.0),
            "°",
        )?;
        n.check(
            "w_max_tracking_error",
            c.w_max_tracking_error,
            Rule::open(0.0, 1.0),
            "",
        )?;
        n.check("bias_pressure_pa", c.bias_pressure_pa, Rule::Positive, "Pa")?;
        n.check(
            "travel_margin_pa",
            c.travel_margin_pa,
            Rule::NonNegative,
            "Pa",
        )?;
        n.require(
            c.bias_pressure_pa - c.travel_margin_pa > 0.0
                && c.bias_pressure_pa + c.travel_margin_pa < relief_pa,
            "bias_pressure_pa",
            c.bias_pressure_pa,
            "bias ± travel_margin_pa must lie inside (0, relief pressure)",
        )
    }
}

impl ControllerParams {
    /// The node set's limit settings (docs/limits.md).
    fn validate_limits(&self, n: &Section) -> Result<(), BadParam> {
        n.check(
            "min_gain_margin",
            self.min_gain_margin,
            Rule::closed(1.0, 100.0),
            "",
        )?;
        n.check(
            "assumed_delay_periods",
            self.assumed_delay_periods.into(),
            Rule::closed(0.0, 100_000.0),
            "periods",
        )?;
        crate::motion_limits!(self).check(&AXIS_NAMES, n)?;
        check_saturation(
            &AXIS_NAMES,
            &self.saturation_error,
            self.saturation_periods,
            n,
        )
    }
}

impl CncParams {
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let k = self;
        n.check(
            "non_repeatable_tau_s",
            k.non_repeatable_tau_s,
            Rule::Positive,
            "s",
        )?;
        n.check_all(
            Rule::NonNegative,
            "m",
            &[
                ("non_repeatable_rms_m", k.non_repeatable_rms_m),
                ("scale_resolution_m", k.scale_resolution_m),
                ("scale_noise_rms_m", k.scale_noise_rms_m),
            ],
        )?;
        n.check("latency_s", k.latency_s, Rule::NonNegative, "s")?;
        // A lead, gain or time below 1e-6 (in its SI unit) is a typo, not a machine.
        for (key, arr, reason) in [
            (
                "screw_lead_m",
                k.screw_lead_m,
                "each must be finite and ≥ 1e-6 m",
            ),
            ("kv_per_s", k.kv_per_s, "each must be finite and ≥ 1e-6 1/s"),
            (
                "glitch_time_s",
                k.glitch_time_s,
                "each must be finite and ≥ 1e-6 s",
            ),
        ] {
            n.require(
                arr.iter().all(|x| x.is_finite() && *x >= 1e-6),
                key,
                format!("{arr:?}"),
                reason,
            )?;
        }
        for (key, arr) in [
            ("pitch_cumulative", k.pitch_cumulative),
            ("cyclic_amplitude_m", k.cyclic_amplitude_m),
            ("cyclic_phase_rad", k.cyclic_phase_rad),
            ("glitch_amplitude_m", k.glitch_amplitude_m),
        ] {
            n.require(
                arr.iter().all(|x| x.is_finite()),
                key,
                format!("{arr:?}"),
                "each must be finite",
            )?;
        }
        for b in k.backlash_m {
            n.check("backlash_m", b, Rule::NonNegative, "m")?;
        }
        n.check(
            "velocity_feedforward",
            k.velocity_feedforward,
            Rule::closed(0.0, 1.0),
            "",
        )
    }
}

impl FineFeedParams {
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let f = self;
        n.check("radius_m", f.radius_m, Rule::Positive, "m")?;
        n.check("feed_m_per_s", f.feed_m_per_s, Rule::Positive, "m/s")?;
        n.check(
            "roundness_cutoff_upr",
            f.roundness_cutoff_upr,
            Rule::Positive,
            "undulations/rev",
        )?;
        n.check(
            "better_valve_speedup",
            f.better_valve_speedup,
            Rule::Positive,
            "",
        )?;
        n.check(
            "feedforward_smoothing_s",
            f.feedforward_smoothing_s,
            Rule::Positive,
            "s",
        )?;
        n.check(
            "lead_in_revolutions",
            f.lead_in_revolutions,
            Rule::NonNegative,
            "",
        )?;
        n.check("warmup_s", f.warmup_s, Rule::NonNegative, "s")?;
        n.require(
            f.workpiece_point_m.iter().all(|x| x.is_finite())
                && f.start_angle_rad.is_finite()
                && f.distortion_phi0_rad.is_finite(),
            "workpiece_point_m/start_angle_rad/distortion_phi0_rad",
            format!("{:?}", f.workpiece_point_m),
            "must be finite",
        )?;
        n.check(
            "distortion_delta",
            f.distortion_delta,
            Rule::open(-0.01, 0.01),
            "(the fine stage moves µm)",
        )?;
        n.require(
            f.roundness_bins >= 16 && f.record_every > 0,
            "roundness_bins/record_every",
            format!("{}/{}", f.roundness_bins, f.record_every),
            "need ≥ 16 cells and record_every ≥ 1",
        )
    }
}

impl IdentificationParams {
    /// `relief_pa` [Pa] bounds every pressure.
    fn validate(&self, n: &Section, relief_pa: f64) -> Result<(), BadParam> {
        let i = self;
        n.require(
            i.levels >= 3 && i.hold_s > i.average_s && i.average_s > 0.0 && i.ramp_s >= 0.0,
            "levels/hold_s/average_s",
            format!("{}/{}/{}", i.levels, i.hold_s, i.average_s),
            "need ≥ 3 levels and hold_s > average_s > 0",
        )?;
        n.check(
            "max_pressure_pa",
            i.max_pressure_pa,
            Rule::above_up_to(0.0, relief_pa),
            "Pa (the relief pressure)",
        )?;
        n.require(
            !i.prediction_pressures_pa.is_empty()
                && i.prediction_pressures_pa
                    .iter()
                    .all(|p| Rule::above_up_to(0.0, relief_pa).holds(*p)),
            "prediction_pressures_pa",
            format!("{:?}", i.prediction_pressures_pa),
            "need ≥ 1 pressure, each in (0, relief pressure]",
        )?;
        n.check(
            "prediction_min_share",
            i.prediction_min_share,
            Rule::from_below(0.0, 1.0),
            "",
        )
    }
}
