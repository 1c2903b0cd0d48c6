//! Per-axis slew-rate limit of the set-point: the reference the loop follows moves towards the
//! accepted target at no more than `rate[i]` per second on axis i (m/s or rad/s), so that a
//! step, or a flood of set-points, never asks the loop for more than it can follow.

/// The slewed reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Slew {
    /// Largest speed per axis (m/s or rad/s); +∞ = no limit.
    pub rate: Vec<f64>,
    reference: Vec<f64>,
}

impl Slew {
    /// Start at `at` with speed limits `rate` (each positive; +∞ allowed).
    pub fn new(rate: &[f64], at: &[f64]) -> Result<Self, String> {
        if rate.len() != at.len() || rate.iter().any(|r| !(*r > 0.0)) {
            return Err(format!(
                "slew rates {rate:?} must be positive, one per axis ({} axes)",
                at.len()
            ));
        }
        Ok(Slew {
            rate: rate.to_vec(),
            reference: at.to_vec(),
        })
    }

    /// One period `dt` [s] towards `target`: the new reference.
    pub fn step(&mut self, target: &[f64], dt: f64) -> &[f64] {
        for (i, r) in self.reference.iter_mut().enumerate() {
            let d = target[i] - *r;
            let m = self.rate[i] * dt;
            *r += d.clamp(-m, m);
        }
        &self.reference
    }

    /// Whether the reference has reached `target` on every axis.
    pub fn arrived(&self, target: &[f64]) -> bool {
        self.reference.iter().zip(target).all(|(r, t)| r == t)
    }

    /// The present reference.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// Jump the reference to `at` (after a trip, the loop restarts from where it holds).
    pub fn reset(&mut self, at: &[f64]) {
        self.reference.copy_from_slice(at);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_at_the_rate_per_axis_and_lands_exactly() {
        let mut s = Slew::new(&[1e-3, f64::INFINITY], &[0.0, 0.0]).unwrap();
        let dt = 1e-3;
        let r = s.step(&[10e-6, 5e-6], dt).to_vec();
        assert!((r[0] - 1e-6).abs() < 1e-18 && r[1] == 5e-6);
        for _ in 0..8 {
            s.step(&[10e-6, 5e-6], dt);
        }
        assert!(!s.arrived(&[10e-6, 5e-6]));
        // The tenth step lands within rounding; the eleventh at the latest exactly.
        s.step(&[10e-6, 5e-6], dt);
        s.step(&[10e-6, 5e-6], dt);
        assert!(s.arrived(&[10e-6, 5e-6]), "{:?}", s.reference());
        assert!(Slew::new(&[0.0], &[0.0]).is_err());
    }
}
