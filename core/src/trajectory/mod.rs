//! Setpoint trajectories as pure functions of time: `setpoint(t)` has no state, so the
//! in-process loop and a ROS node sampling on its own timer get the same values.

pub mod circle;
pub mod ellipse;
pub mod multisine;
pub mod program;
pub mod sine_scan;
pub mod tanh_steps;

pub use circle::CircleTrajectory;

use thiserror::Error;

/// Errors building a trajectory.
#[derive(Debug, Error, PartialEq)]
pub enum TrajectoryError {
    /// A parameter outside its valid range.
    #[error("{trajectory} trajectory: `{field}` = {value}: {reason}")]
    InvalidParam {
        /// Trajectory kind, e.g. "circle".
        trajectory: &'static str,
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
}

/// A setpoint trajectory over a finite duration, generic in its number of components.
pub trait Trajectory {
    /// Number of components of `setpoint` (e.g. 2 for x, y).
    fn dim(&self) -> usize;
    /// Time after which the setpoint no longer changes [s].
    fn duration_s(&self) -> f64;
    /// Setpoint at time `t_s` [s] after the start; components in SI units (m, rad).
    fn setpoint(&self, t_s: f64) -> Vec<f64>;
}

/// Sample instants k/rate for k = 0..=⌈duration·rate⌉ [s], computed from k (not by repeated
/// addition, which would drift by ~1e-12 s over 10⁵ samples). Empty if an argument is not
/// finite and positive (duration 0 gives the single instant 0).
pub fn sample_times(duration_s: f64, rate_hz: f64) -> Vec<f64> {
    if !(duration_s.is_finite() && duration_s >= 0.0 && rate_hz.is_finite() && rate_hz > 0.0) {
        return Vec::new();
    }
    let n = (duration_s * rate_hz - 1e-9).ceil().max(0.0) as usize;
    (0..=n).map(|k| k as f64 / rate_hz).collect()
}

/// Euclidean norm of a vector of any length.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Euclidean distance between two points of equal dimension (extra components of the longer
/// one are ignored).
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_times_cover_the_duration_without_drift() {
        let t = sample_times(78.539_816_339_744_83, 1240.0);
        assert_eq!(t.len(), 97_391); // ⌈78.5398 s·1240 Hz⌉ = 97 390 intervals, 97 391 instants
        assert_eq!(t[0], 0.0);
        assert_eq!(t[1240], 1.0);
        assert!(*t.last().unwrap() >= 78.539_816_339_744_83);
        assert_eq!(sample_times(0.0, 1240.0), vec![0.0]);
        assert!(sample_times(f64::NAN, 1240.0).is_empty());
    }

    #[test]
    fn norm_and_distance() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        assert_eq!(distance(&[1.0, 1.0, 1.0], &[2.0, 3.0, 3.0]), 3.0);
    }
}
