//! The ranges of the tripod's parameters, one function per node section, in the shared
//! [`crate::rules`]; the error names the file, node and key. The node-set fields have their
//! own `validate_node`, which the nodes call on the values they were launched with.

use super::params::{
    ApaDriverParams, ControllerParams, ExperimentParams, FusionParams, StageSimParams, TripodParams,
};
use super::TripodError;
use crate::limits::settings::check_saturation;
use crate::limits::tripod::AXIS_NAMES;
use crate::rules::{BadParam, Rule, Section};

/// The loop rate every node of the set must keep.
const NODE_RATE: Rule = Rule::above_up_to(0.0, 20_000.0);

impl StageSimParams {
    /// The node-set fields' ranges.
    pub fn validate_node(&self, n: &Section) -> Result<(), BadParam> {
        n.check("rate_hz", self.rate_hz, NODE_RATE, "Hz")?;
        for (i, w) in self.apa_wiring.iter().enumerate() {
            n.check(&format!("apa_wiring[{i}]"), *w, Rule::closed(-1.0, 1.0), "")?;
        }
        n.check(
            "real_time_factor",
            self.real_time_factor,
            Rule::above_up_to(0.0, 100.0),
            "",
        )
    }

    /// Every field's range (the node-set ones included).
    pub fn validate(&self, n: &Section) -> Result<(), BadParam> {
        n.check(
            "physics_substeps",
            self.physics_substeps.into(),
            Rule::closed(1.0, 100.0),
            "",
        )?;
        n.check(
            "mechanical_damping_ratio",
            self.mechanical_damping_ratio,
            Rule::from_below(0.0, 0.5),
            "",
        )?;
        n.check(
            "flexure5_coupling_nm_per_rad",
            self.flexure5_coupling_nm_per_rad,
            Rule::Finite,
            "N·m/rad",
        )?;
        self.accelerometer
            .validate("accelerometer")
            .map_err(|e| n.bad("accelerometer", "", e.to_string()))?;
        self.validate_node(n)
    }
}

impl ControllerParams {
    /// The node-set fields' ranges.
    pub fn validate_node(&self, n: &Section) -> Result<(), BadParam> {
        n.check(
            "rate_hz",
            self.rate_hz,
            Rule::closed(1000.0, 20_000.0),
            "Hz (the electrical pole is at ≈ 2 kHz)",
        )?;
        n.require(self.stale_periods > 0, "stale_periods", 0, "must be ≥ 1")?;
        for k in self.node_k_fl_per_s {
            n.check("node_k_fl_per_s", k, Rule::Positive, "1/s")?;
        }
        for (k, r) in [
            ("k_fl_per_s", self.k_fl_per_s[0]),
            ("k_fl_per_s", self.k_fl_per_s[1]),
            ("k_fl_per_s", self.k_fl_per_s[2]),
            ("reference_smoother_hz", self.reference_smoother_hz),
        ] {
            n.check(
                k,
                r,
                Rule::Positive,
                if k == "k_fl_per_s" { "1/s" } else { "Hz" },
            )?;
        }
        for i in 0..3 {
            let (lo, hi) = (self.workspace_min[i], self.workspace_max[i]);
            n.require(
                lo.is_finite() && hi.is_finite() && lo < hi,
                "workspace_min/workspace_max",
                format!("[{lo}, {hi}]"),
                "must be finite with min < max on every axis",
            )?;
        }
        self.validate_limits(n)
    }

    /// The node set's limit settings (docs/limits.md).
    fn validate_limits(&self, n: &Section) -> Result<(), BadParam> {
        n.check(
            "stroke_margin_m",
            self.stroke_margin_m,
            Rule::NonNegative,
            "m",
        )?;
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

    /// Every field's range (the node-set ones included).
    pub fn validate(&self, n: &Section) -> Result<(), BadParam> {
        n.check(
            "sample_time_s",
            self.sample_time_s,
            Rule::above_up_to(0.0, 1e-3),
            "s (the electrical pole is at ≈ 2 kHz)",
        )?;
        n.check(
            "compensator_filter_hz",
            self.compensator_filter_hz,
            Rule::NonNegative,
            "Hz (0: no filter)",
        )?;
        n.check(
            "reference_max_frequency_hz",
            self.reference_max_frequency_hz,
            Rule::Positive,
            "Hz",
        )?;
        self.validate_node(n)
    }
}

impl ApaDriverParams {
    /// The node-set fields' ranges (the APA's own in [`crate::actuator::apa::ApaParams::validate`]).
    pub fn validate_node(&self, n: &Section) -> Result<(), BadParam> {
        n.check("rate_hz", self.rate_hz, NODE_RATE, "Hz")?;
        n.require(
            self.watchdog_periods > 0,
            "watchdog_periods",
            0,
            "must be ≥ 1",
        )?;
        n.check("hold_s", self.hold_s, Rule::NonNegative, "s")?;
        n.check("ramp_s", self.ramp_s, Rule::Positive, "s")
    }
}

impl FusionParams {
    /// Every field's range.
    pub fn validate(&self, n: &Section) -> Result<(), BadParam> {
        n.check("rate_hz", self.rate_hz, NODE_RATE, "Hz")?;
        n.check(
            "observer_bandwidth_hz",
            self.observer_bandwidth_hz,
            Rule::Positive,
            "Hz",
        )
    }
}

impl TripodParams {
    /// Check every range; the error names file, node and key.
    pub fn validate(&self) -> Result<(), TripodError> {
        let f = self.source_name.as_str();
        self.stage_sim.validate(&Section::new(f, "stage_sim"))?;
        self.apa_driver.validate()?;
        self.apa_driver_node
            .validate_node(&Section::new(f, "apa_driver"))?;
        self.sensor_fusion
            .validate(&Section::new(f, "sensor_fusion"))?;
        self.controller.validate(&Section::new(f, "controller"))?;
        let oma_max = self.experiments.oma_duration_s / self.controller.sample_time_s;
        self.experiments
            .validate(&Section::new(f, "experiments"), oma_max)?;
        Ok(())
    }
}

impl ExperimentParams {
    /// Every field's range; `oma_max` is the OMA record's length in controller samples.
    pub fn validate(&self, n: &Section, oma_max: f64) -> Result<(), BadParam> {
        let e = self;
        n.check_all(
            Rule::Positive,
            "s",
            &[
                ("pyramid_duration_s", e.pyramid_duration_s),
                ("plateau_guard_s", e.plateau_guard_s),
                ("tracking_fade_s", e.tracking_fade_s),
                ("tracking_settle_s", e.tracking_settle_s),
                ("tracking_measure_s", e.tracking_measure_s),
                ("oma_duration_s", e.oma_duration_s),
            ],
        )?;
        n.check_all(
            Rule::Positive,
            "Hz",
            &[
                ("tracking_f_min_hz", e.tracking_f_min_hz),
                ("tracking_f_max_hz", e.tracking_f_max_hz),
                ("tracking_f_step_hz", e.tracking_f_step_hz),
                ("tracking_rolloff_hz", e.tracking_rolloff_hz),
            ],
        )?;
        n.check(
            "pyramid_lambda_per_s",
            e.pyramid_lambda_per_s,
            Rule::Positive,
            "1/s",
        )?;
        n.require(e.pyramid_steps_up > 0, "pyramid_steps_up", 0, "must be ≥ 1")?;
        n.require(
            e.pyramid_peaks
                .iter()
                .chain(&e.tracking_rms)
                .chain(&e.tracking_offset)
                .all(|v| v.is_finite()),
            "pyramid_peaks/tracking_rms",
            "",
            "must be finite",
        )?;
        n.require(
            e.tracking_settle_s >= e.tracking_fade_s,
            "tracking_settle_s",
            e.tracking_settle_s,
            "must not be shorter than tracking_fade_s",
        )?;
        let periods = e.tracking_measure_s * e.tracking_f_step_hz;
        n.require(
            (periods - periods.round()).abs() <= 1e-9,
            "tracking_measure_s",
            e.tracking_measure_s,
            "must hold a whole number of periods 1/tracking_f_step_hz",
        )?;
        for f in &e.report_frequencies_hz {
            let k = (f - e.tracking_f_min_hz) / e.tracking_f_step_hz;
            n.require(
                k >= -1e-9 && (k - k.round()).abs() < 1e-9 && *f <= e.tracking_f_max_hz + 1e-9,
                "report_frequencies_hz",
                f,
                "must lie on the tracking frequency grid",
            )?;
        }
        n.require(
            (e.oma_segment as usize).is_power_of_two() && e.oma_segment as f64 <= oma_max,
            "oma_segment",
            e.oma_segment,
            "must be a power of two and fit in oma_duration_s",
        )?;
        n.require(
            e.oma_excitation_rms
                .iter()
                .all(|v| Rule::NonNegative.holds(*v)),
            "oma_excitation_rms",
            "",
            "must be finite and ≥ 0",
        )
    }
}
