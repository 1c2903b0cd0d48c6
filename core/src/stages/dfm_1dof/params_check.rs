//! The ranges of the DFM's parameters, one function per node section, in the shared
//! [`crate::rules`]; the error names the file, node and key.

use super::params::{
    ControllerParams, DfmParams, IdentificationParams, StageSimParams, VcmDriverParams,
};
use super::DfmError;
use crate::limits::soft::SoftLimits;
use crate::rules::{BadParam, Rule, Section};

/// The stage's one task axis, as the limits name it.
const AXES: [&str; 1] = ["x"];

/// Publication and loop rates of the node set [Hz].
const RATE: Rule = Rule::above_up_to(0.0, 20_000.0);

impl DfmParams {
    /// Check ranges; the error names file, node and key.
    pub fn validate(&self) -> Result<(), DfmError> {
        let f = self.source_name.as_str();
        self.stage_sim.validate(&Section::new(f, "stage_sim"))?;
        self.vcm_driver.validate(&Section::new(f, "vcm_driver"))?;
        self.controller.validate(&Section::new(f, "controller"))?;
        self.identification
            .validate(f, self.controller.sample_time)?;
        Ok(())
    }
}

impl StageSimParams {
    /// Mechanism, encoder and the node set's rates.
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let s = self;
        n.check(
            "mechanical_damping_ratio",
            s.mechanical_damping_ratio,
            Rule::open(0.0, 1.0),
            "",
        )?;
        n.check(
            "encoder_resolution",
            s.encoder_resolution,
            Rule::Positive,
            "m",
        )?;
        n.check("rate_hz", s.rate_hz, RATE, "Hz")?;
        n.check(
            "guide_friction_n",
            s.guide_friction_n,
            Rule::NonNegative,
            "N",
        )?;
        n.check(
            "guide_friction_velocity",
            s.guide_friction_velocity,
            Rule::Positive,
            "m/s",
        )?;
        n.check(
            "real_time_factor",
            s.real_time_factor,
            Rule::above_up_to(0.0, 100.0),
            "",
        )?;
        Ok(())
    }
}

impl VcmDriverParams {
    /// DAC, amplifier, VCM and the driver node's watchdog.
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let v = self;
        n.check("dac_gain", v.dac_gain, Rule::Positive, "V/V")?;
        n.check("dac_range", v.dac_range, Rule::Positive, "V")?;
        n.check(
            "dac_bits",
            v.dac_bits.into(),
            Rule::closed(2.0, 32.0),
            "bit",
        )?;
        n.check("amplifier_gain", v.amplifier_gain, Rule::Positive, "A/V")?;
        n.check("current_limit", v.current_limit, Rule::Positive, "A")?;
        n.check(
            "output_resistance",
            v.output_resistance,
            Rule::Positive,
            "Ω",
        )?;
        n.check(
            "current_noise_rms",
            v.current_noise_rms,
            Rule::NonNegative,
            "A",
        )?;
        n.check("force_constant", v.force_constant, Rule::Positive, "N/A")?;
        n.check(
            "back_emf_constant",
            v.back_emf_constant,
            Rule::NonNegative,
            "V·s/m",
        )?;
        n.check("rate_hz", v.rate_hz, RATE, "Hz")?;
        n.require(v.watchdog_periods > 0, "watchdog_periods", 0, "must be > 0")?;
        Ok(())
    }
}

impl ControllerParams {
    /// Sample time, PID gains and the node set's limits.
    fn validate(&self, n: &Section) -> Result<(), BadParam> {
        let c = self;
        n.check(
            "sample_time",
            c.sample_time,
            Rule::above_up_to(0.0, 0.01),
            "s (the loop needs >= 100 Hz)",
        )?;
        n.check(
            "loop_delay_samples",
            c.loop_delay_samples.into(),
            Rule::closed(0.0, 100.0),
            "samples",
        )?;
        n.check(
            "derivative_filter_ratio",
            c.derivative_filter_ratio,
            Rule::Positive,
            "",
        )?;
        n.check("rate_hz", c.rate_hz, RATE, "Hz")?;
        n.check("kp", c.kp, Rule::NonNegative, "N/m")?;
        n.check("ki", c.ki, Rule::NonNegative, "N/(m·s)")?;
        n.check("kd", c.kd, Rule::NonNegative, "N·s/m")?;
        n.require(c.stale_periods > 0, "stale_periods", 0, "must be > 0")?;
        n.check(
            "assumed_delay_periods",
            c.assumed_delay_periods.into(),
            Rule::closed(0.0, 20.0),
            "periods",
        )?;
        n.check("max_offset_m", c.max_offset_m, Rule::Positive, "m")?;
        n.check("stroke_margin_m", c.stroke_margin_m, Rule::NonNegative, "m")?;
        n.check(
            "min_gain_margin",
            c.min_gain_margin,
            Rule::closed(1.0, 1e6),
            "",
        )?;
        crate::motion_limits!(c).check(&AXES, n)?;
        SoftLimits::new(&AXES, &[c.soft_min], &[c.soft_max], &[c.max_offset_m])
            .map(|_| ())
            .map_err(|e| n.bad("soft_min", c.soft_min, e))
    }
}

impl IdentificationParams {
    /// Check ranges (`sample_time` [s] is the controller's, which the sweep must resolve).
    fn validate(&self, source_name: &str, sample_time: f64) -> Result<(), BadParam> {
        let i = self;
        let n = Section::new(source_name, "identification");
        n.require(
            !i.static_forces.is_empty()
                && i.static_forces.iter().all(|f| f.is_finite() && *f != 0.0),
            "static_forces",
            format!("{:?}", i.static_forces),
            "must be a non-empty list of non-zero forces",
        )?;
        n.check_all(
            Rule::Positive,
            "s",
            &[
                ("static_settle_time", i.static_settle_time),
                ("static_average_time", i.static_average_time),
                ("decay_duration", i.decay_duration),
                ("sweep_settle_time", i.sweep_settle_time),
                ("sweep_measure_time", i.sweep_measure_time),
                ("zn_window", i.zn_window),
            ],
        )?;
        n.check_all(
            Rule::Positive,
            "m",
            &[
                ("decay_initial_deflection", i.decay_initial_deflection),
                ("zn_kick", i.zn_kick),
                ("scan_slow_amplitude", i.scan_slow_amplitude),
                ("scan_fast_amplitude", i.scan_fast_amplitude),
            ],
        )?;
        n.check(
            "sweep_force_amplitude",
            i.sweep_force_amplitude,
            Rule::Positive,
            "N",
        )?;
        n.check_all(
            Rule::Positive,
            "Hz",
            &[
                ("sweep_f_min", i.sweep_f_min),
                ("sweep_f_max", i.sweep_f_max),
                ("scan_slow_frequency", i.scan_slow_frequency),
                ("scan_fast_frequency", i.scan_fast_frequency),
            ],
        )?;
        n.check("zn_tolerance", i.zn_tolerance, Rule::Positive, "")?;
        n.check(
            "scan_settle_time",
            i.scan_settle_time,
            Rule::NonNegative,
            "s",
        )?;
        n.require(
            i.sweep_f_max > i.sweep_f_min,
            "sweep_f_max",
            i.sweep_f_max,
            "must exceed sweep_f_min",
        )?;
        n.require(
            i.sweep_f_max * sample_time <= 0.1,
            "sweep_f_max",
            i.sweep_f_max,
            "needs >= 10 samples per period at controller.sample_time",
        )?;
        n.require(
            i.sweep_points >= 3,
            "sweep_points",
            i.sweep_points,
            "must be >= 3",
        )?;
        n.require(
            i.scan_measure_periods > 0,
            "scan_measure_periods",
            0,
            "must be >= 1",
        )?;
        Ok(())
    }
}
