//! The ranges of the planar stage's parameters in the shared [`crate::rules`], one function
//! per node section; the error names the file, node and key.

use super::setup::{ControllerParams, StageSimParams};
use crate::limits::soft::SoftLimits;
use crate::rules::{BadParam, Rule, Section};

/// Axes of the per-axis limit vectors, in order.
const AXES: [&str; 3] = ["x", "y", "theta_z"];

impl ControllerParams {
    /// Check ranges outside a file (a live parameter set); the error names the key.
    pub fn validate(&self) -> Result<(), BadParam> {
        self.validate_in(&Section::new("planar_3dof params", "controller"))
    }

    /// Check ranges as the section `n` of a params file.
    pub fn validate_in(&self, n: &Section) -> Result<(), BadParam> {
        n.check_all(
            Rule::NonNegative,
            "(m/m, 1/s, s)",
            &[("kp", self.kp), ("ki", self.ki), ("kd", self.kd)],
        )?;
        let hz = |key, value, rule| n.check(key, value, rule, "Hz");
        hz(
            "derivative_filter_hz",
            self.derivative_filter_hz,
            Rule::Positive,
        )?;
        hz(
            "output_lowpass_hz",
            self.output_lowpass_hz,
            Rule::open(0.0, self.rate_hz / 2.0),
        )?;
        hz("rate_hz", self.rate_hz, Rule::Positive)?;
        n.require(
            self.mode == "closed" || self.mode == "semi_closed",
            "mode",
            format!("{:?}", self.mode),
            "must be \"closed\" or \"semi_closed\"",
        )?;
        n.check("max_offset_m", self.max_offset_m, Rule::Positive, "m")?;
        n.check(
            "max_rotation_rad",
            self.max_rotation_rad,
            Rule::Positive,
            "rad",
        )?;
        n.require(self.stale_periods > 0, "stale_periods", 0, "must be ≥ 1")?;
        self.validate_limits(n)?;
        self.servo_filters()
            .map(|_| ())
            .map_err(|e| n.bad("servo", "(the servo filter section)", e))
    }

    /// The per-axis limits: three values each, slew rates and windows positive, soft limits
    /// inside the hard ones, guard and model values in range.
    fn validate_limits(&self, n: &Section) -> Result<(), BadParam> {
        let hard = [self.max_offset_m, self.max_offset_m, self.max_rotation_rad];
        SoftLimits::new(&AXES, &self.soft_min, &self.soft_max, &hard)
            .map_err(|e| n.bad("soft_min/soft_max", format!("{:?}", self.soft_min), e))?;
        crate::motion_limits!(self).check(&AXES, n)?;
        n.require(
            self.min_gain_margin.is_finite() && self.min_gain_margin >= 1.0,
            "min_gain_margin",
            self.min_gain_margin,
            "must be finite and ≥ 1",
        )?;
        n.require(
            self.model_delay_periods <= 100,
            "model_delay_periods",
            self.model_delay_periods,
            "must be ≤ 100",
        )?;
        n.check(
            "stroke_margin_m",
            self.stroke_margin_m,
            Rule::NonNegative,
            "m",
        )?;
        n.check(
            "command_margin_m",
            self.command_margin_m,
            Rule::from_below(0.0, self.max_offset_m),
            "m",
        )
    }
}

impl StageSimParams {
    /// The stage_sim section's own values (the PPCA and probe models check theirs).
    pub fn validate_in(&self, n: &Section) -> Result<(), BadParam> {
        n.check("k_pr", self.k_pr, Rule::Positive, "N/m")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_names_the_key_its_value_and_the_unit() {
        let n = Section::new("p.yaml", "controller");
        let ok = ControllerParams::default();
        assert_eq!(ok.validate_in(&n), Ok(()));
        let bad = ControllerParams {
            output_lowpass_hz: 700.0,
            ..ok.clone()
        };
        assert_eq!(
            bad.validate_in(&n).unwrap_err().to_string(),
            "p.yaml: node \"controller\": parameter output_lowpass_hz = 700 must be in (0, 620) Hz"
        );
        let bad = ControllerParams {
            command_margin_m: ok.max_offset_m,
            ..ok.clone()
        };
        assert_eq!(bad.validate().unwrap_err().key, "command_margin_m");
        let bad = ControllerParams {
            slew_rate: vec![1e-3, 1e-3],
            ..ok
        };
        assert_eq!(bad.validate().unwrap_err().key, "slew_rate");
        let sim = StageSimParams {
            k_pr: f64::NAN,
            ..StageSimParams::default()
        };
        assert!(sim
            .validate_in(&Section::new("p.yaml", "stage_sim"))
            .unwrap_err()
            .reason
            .ends_with("N/m"));
    }
}
