//! Per-axis soft limits (as a PI controller's soft limits): a set-point outside [min, max] on
//! any axis is refused; the soft limits themselves must lie inside the hard limits.

/// Soft limits per axis (m or rad).
#[derive(Debug, Clone, PartialEq)]
pub struct SoftLimits {
    /// Axis names, for the reasons.
    pub axes: Vec<String>,
    /// Lower limit per axis (m or rad).
    pub min: Vec<f64>,
    /// Upper limit per axis (m or rad).
    pub max: Vec<f64>,
}

impl SoftLimits {
    /// Soft limits `min`..`max` that must lie within the hard limits ±`hard` (m or rad).
    pub fn new(axes: &[&str], min: &[f64], max: &[f64], hard: &[f64]) -> Result<Self, String> {
        let n = axes.len();
        if min.len() != n || max.len() != n || hard.len() != n {
            return Err(format!(
                "soft limits need {n} values per bound (axes {axes:?}), got {} and {}",
                min.len(),
                max.len()
            ));
        }
        for i in 0..n {
            let ok = min[i].is_finite() && max[i].is_finite() && min[i] < max[i];
            if !ok || min[i] < -hard[i] || max[i] > hard[i] {
                return Err(format!(
                    "soft limit of {} [{:.3e}, {:.3e}] must be ordered and inside the hard limit ±{:.3e}",
                    axes[i], min[i], max[i], hard[i]
                ));
            }
        }
        Ok(SoftLimits {
            axes: axes.iter().map(|s| s.to_string()).collect(),
            min: min.to_vec(),
            max: max.to_vec(),
        })
    }

    /// Ok if every value of `v` is inside its axis' soft limits, else the reason.
    pub fn check(&self, v: &[f64]) -> Result<(), String> {
        for (i, x) in v.iter().enumerate().take(self.axes.len()) {
            if !(*x >= self.min[i] && *x <= self.max[i]) {
                return Err(format!(
                    "{} = {x:.4e} is outside the soft limits [{:.3e}, {:.3e}]",
                    self.axes[i], self.min[i], self.max[i]
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soft_limits_refuse_outside_and_must_sit_inside_hard() {
        let s =
            SoftLimits::new(&["x", "y"], &[-10e-6, -5e-6], &[20e-6, 5e-6], &[90e-6; 2]).unwrap();
        assert!(s.check(&[19e-6, 0.0]).is_ok());
        assert!(s.check(&[0.0, 6e-6]).unwrap_err().contains("y = 6.0000e-6"));
        assert!(s.check(&[f64::NAN, 0.0]).is_err());
        assert!(SoftLimits::new(&["x"], &[-1e-4], &[1e-5], &[90e-6]).is_err());
        assert!(SoftLimits::new(&["x"], &[1e-5], &[1e-5], &[90e-6]).is_err());
    }
}
