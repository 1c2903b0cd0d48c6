//! The ranges of a controller's limit settings, one rule set for every stage: the per-axis
//! slew rates, on-target windows and guard errors are positive with one value per axis, the
//! settle time and the guards' period counts bounded. A stage's params check calls these on its
//! [`MotionLimits`] (built by `motion_limits!`) instead of writing the same rules out again.

use super::motion::MotionLimits;
use crate::rules::{BadParam, Rule, Section};

/// Longest settle time an on-target flag may ask for [s]: longer is a typo (ms for s), not a
/// window a loop waits in.
pub const MAX_SETTLE_TIME_S: f64 = 10.0;
/// Most consecutive periods a guard may count before it trips [-] (100 s at 1 kHz).
pub const MAX_GUARD_PERIODS: u32 = 100_000;

impl MotionLimits<'_> {
    /// Check the settings of a stage whose task axes are `axes`, as the section `n` of a
    /// params file; the error names the key, its value and the rule.
    pub fn check(&self, axes: &[&str], n: &Section) -> Result<(), BadParam> {
        for (key, v, unit) in [
            ("slew_rate", self.slew_rate, "m/s or rad/s"),
            ("on_target_window", self.window, "m or rad"),
            ("divergence_error", self.divergence_error, "m or rad"),
        ] {
            positive_per_axis(n, axes, key, v, unit)?;
        }
        n.check(
            "settle_time_s",
            self.settle_time_s,
            Rule::closed(0.0, MAX_SETTLE_TIME_S),
            "s",
        )?;
        guard_periods(n, "divergence_periods", self.divergence_periods)
    }
}

/// Check the saturation guard's settings: `error` per axis of `axes` [m or rad], positive, and
/// `periods` in 1..=[`MAX_GUARD_PERIODS`].
pub fn check_saturation(
    axes: &[&str],
    error: &[f64],
    periods: u32,
    n: &Section,
) -> Result<(), BadParam> {
    positive_per_axis(n, axes, "saturation_error", error, "m or rad")?;
    guard_periods(n, "saturation_periods", periods)
}

/// `key` holds one finite, positive value per axis.
fn positive_per_axis(
    n: &Section,
    axes: &[&str],
    key: &str,
    v: &[f64],
    unit: &str,
) -> Result<(), BadParam> {
    let count = match axes.len() {
        1 => "1 value".to_string(),
        k => format!("{k} values"),
    };
    n.require(
        v.len() == axes.len() && v.iter().all(|&x| Rule::Positive.holds(x)),
        key,
        format!("{v:?}"),
        &format!(
            "needs {count} ({}), each finite and > 0 ({unit})",
            axes.join(", ")
        ),
    )
}

/// A guard's period count is in 1..=[`MAX_GUARD_PERIODS`].
fn guard_periods(n: &Section, key: &str, v: u32) -> Result<(), BadParam> {
    n.require(
        (1..=MAX_GUARD_PERIODS).contains(&v),
        key,
        v,
        &format!("must be in 1..={MAX_GUARD_PERIODS} periods"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_is_checked_with_its_key_and_axis_count() {
        let n = Section::new("p.yaml", "controller");
        let axes = ["x", "y", "theta_z"];
        let l = MotionLimits {
            slew_rate: &[1e-3, 1e-3, 1e-2],
            window: &[1e-7, 1e-7, 1e-6],
            settle_time_s: 0.02,
            divergence_error: &[5e-6, 5e-6, 5e-5],
            divergence_periods: 25,
        };
        assert_eq!(l.check(&axes, &n), Ok(()));
        let short = MotionLimits {
            slew_rate: &[1e-3, 1e-3],
            ..l
        };
        let e = short.check(&axes, &n).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.yaml: node \"controller\": parameter slew_rate = [0.001, 0.001] needs 3 values (x, y, theta_z), each finite and > 0 (m/s or rad/s)"
        );
        let nan = MotionLimits {
            window: &[1e-7, f64::NAN, 1e-6],
            ..l
        };
        assert_eq!(nan.check(&axes, &n).unwrap_err().key, "on_target_window");
        let zero = MotionLimits {
            divergence_error: &[5e-6, 0.0, 5e-5],
            ..l
        };
        assert_eq!(zero.check(&axes, &n).unwrap_err().key, "divergence_error");
        let slow = MotionLimits {
            settle_time_s: 10.5,
            ..l
        };
        assert_eq!(slow.check(&axes, &n).unwrap_err().key, "settle_time_s");
        for bad in [0, MAX_GUARD_PERIODS + 1] {
            let g = MotionLimits {
                divergence_periods: bad,
                ..l
            };
            assert_eq!(g.check(&axes, &n).unwrap_err().key, "divergence_periods");
        }
        assert_eq!(check_saturation(&["x"], &[1e-6], 200, &n), Ok(()));
        let e = check_saturation(&["x"], &[1e-6, 1e-6], 200, &n).unwrap_err();
        assert!(e.reason.starts_with("needs 1 value (x)"), "{e}");
        assert_eq!(
            check_saturation(&["x"], &[1e-6], 0, &n).unwrap_err().key,
            "saturation_periods"
        );
    }
}
