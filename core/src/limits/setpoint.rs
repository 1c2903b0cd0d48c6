//! The order in which a stage's set-point is checked, the same for every stage: finite, inside
//! the hard workspace, inside the soft limits, reachable by the actuators (the stage's own
//! kinematics, passed in). A refusal carries its kind — counted per kind on /diagnostics — and
//! the reason. Also the live rule on hard limits: never raised above the params file's values.

use super::soft::SoftLimits;

/// Why a set-point was refused: the kind (`non_finite`, `workspace`, `soft_limit`,
/// `unreachable`) and the reason.
pub type Refusal = (&'static str, String);

/// A stage's set-point limits per task axis (m or rad).
#[derive(Debug, Clone, PartialEq)]
pub struct SetpointLimits {
    /// Hard workspace, lower bound per axis.
    pub hard_lo: Vec<f64>,
    /// Hard workspace, upper bound per axis.
    pub hard_hi: Vec<f64>,
    /// Soft limits (inside the hard ones).
    pub soft: SoftLimits,
}

impl SetpointLimits {
    /// Check `v` in order; `reach` maps it through the stage's inverse kinematics and checks
    /// the actuator strokes.
    pub fn check(
        &self,
        v: &[f64],
        reach: impl FnOnce(&[f64]) -> Result<(), String>,
    ) -> Result<(), Refusal> {
        let n = self.soft.axes.len();
        if v.len() != n || v.iter().any(|x| !x.is_finite()) {
            return Err((
                "non_finite",
                format!("set-point rejected: {v:?} needs {n} finite values; holding"),
            ));
        }
        for i in 0..n {
            let (lo, hi) = (self.hard_lo[i], self.hard_hi[i]);
            if !(lo..=hi).contains(&v[i]) {
                return Err((
                    "workspace",
                    format!(
                        "set-point rejected: {} = {:.4e} is outside the workspace [{lo:.3e}, {hi:.3e}]; holding",
                        self.soft.axes[i], v[i]
                    ),
                ));
            }
        }
        self.soft
            .check(v)
            .map_err(|e| ("soft_limit", format!("set-point rejected: {e}; holding")))?;
        reach(v).map_err(|e| {
            (
                "unreachable",
                format!("set-point rejected: {v:.4?}: {e}; holding"),
            )
        })
    }
}

/// The live rule on hard limits: each `(name, new, file)` may be lowered, never raised above
/// the params file's value.
pub fn not_raised(limits: &[(&str, f64, f64)]) -> Result<(), String> {
    for &(name, new, file) in limits {
        if !(new <= file) {
            return Err(format!(
                "hard limit {name} {new:.3e} may not exceed the params file's {file:.3e}"
            ));
        }
    }
    Ok(())
}

/// The live rule on safety settings: each `(name, new, file)` may be raised, never lowered
/// below the params file's value.
pub fn not_lowered(settings: &[(&str, f64, f64)]) -> Result<(), String> {
    for &(name, new, file) in settings {
        if !(new >= file) {
            return Err(format!(
                "{name} {new} may not be lowered below the params file's {file}"
            ));
        }
    }
    Ok(())
}

/// The settings of a controller's divergence and saturation guards, per axis `m` or `rad`.
#[derive(Debug, Clone, Copy)]
pub struct GuardSettings<'a> {
    /// Tracking error that counts as diverging, per axis [m or rad].
    pub divergence_error: &'a [f64],
    /// Consecutive periods over it that trip [-].
    pub divergence_periods: u32,
    /// Tracking error that counts while the command is clamped, per axis [m or rad].
    pub saturation_error: &'a [f64],
    /// Consecutive clamped periods over it that trip [-].
    pub saturation_periods: u32,
}

/// The live rule on the guards' settings `now` against the params file's `file` (axes named
/// `axes`): each may be lowered (a guard that trips sooner), never raised.
pub fn guard_not_weakened(
    axes: &[&str],
    now: GuardSettings,
    file: GuardSettings,
) -> Result<(), String> {
    let per_axis = |name: &str, now: &[f64], file: &[f64]| -> Vec<(String, f64, f64)> {
        let both = now.iter().zip(file);
        let rows = axes.iter().zip(both);
        rows.map(|(a, (n, f))| (format!("{name}[{a}]"), *n, *f))
            .collect()
    };
    let mut settings = per_axis(
        "divergence_error",
        now.divergence_error,
        file.divergence_error,
    );
    settings.extend(per_axis(
        "saturation_error",
        now.saturation_error,
        file.saturation_error,
    ));
    for (name, n, f) in [
        (
            "divergence_periods",
            now.divergence_periods,
            file.divergence_periods,
        ),
        (
            "saturation_periods",
            now.saturation_periods,
            file.saturation_periods,
        ),
    ] {
        settings.push((name.into(), n.into(), f.into()));
    }
    for (name, new, was) in settings {
        if !(new <= was) {
            return Err(format!(
                "{name} {new} may not be raised above the params file's {was}: it would weaken the divergence guard"
            ));
        }
    }
    Ok(())
}

/// The loop-check settings of every stage's controller, `[min_gain_margin [-],
/// assumed_delay_periods [-], stroke_margin_m [m]]`: a live change may tighten them, never
/// loosen them below the params file's `file`.
pub fn safety_not_lowered(now: [f64; 3], file: [f64; 3]) -> Result<(), String> {
    let names = [
        "min_gain_margin",
        "assumed_delay_periods",
        "stroke_margin_m",
    ];
    let settings: Vec<(&str, f64, f64)> = (0..3).map(|i| (names[i], now[i], file[i])).collect();
    not_lowered(&settings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_come_in_order_with_their_kind() {
        let l = SetpointLimits {
            hard_lo: vec![-10e-3],
            hard_hi: vec![10e-3],
            soft: SoftLimits::new(&["x"], &[-5e-3], &[8e-3], &[10e-3]).unwrap(),
        };
        let stroke = |v: &[f64]| {
            if v[0].abs() <= 7e-3 {
                Ok(())
            } else {
                Err("beyond the stroke".to_string())
            }
        };
        assert!(l.check(&[1e-3], stroke).is_ok());
        assert_eq!(l.check(&[f64::NAN], stroke).unwrap_err().0, "non_finite");
        assert_eq!(l.check(&[11e-3], stroke).unwrap_err().0, "workspace");
        assert_eq!(l.check(&[-6e-3], stroke).unwrap_err().0, "soft_limit");
        let (kind, why) = l.check(&[7.5e-3], stroke).unwrap_err();
        assert!(kind == "unreachable" && why.contains("stroke"), "{why}");
        assert!(not_raised(&[("max_offset_m", 1.0, 10e-3)])
            .unwrap_err()
            .contains("max_offset_m"));
        assert!(not_raised(&[("max_offset_m", 5e-3, 10e-3)]).is_ok());
        assert!(not_raised(&[("max_offset_m", f64::NAN, 10e-3)]).is_err());
        assert!(not_lowered(&[("min_gain_margin", 1.0, 1.2)]).is_err());
    }
}
