//! Band-limited random set-points as a random-phase multisine, generic over the number of axes:
//! paper 001's "uniformly distributed random signal with a frequency content limited by a
//! continuous filter" (§5.3), used by the tripod's tracking tests and by the `trajectory`
//! node's `random` program.
//!
//! One component every `f_step` Hz from `f_min` to `f_max`; amplitudes shaped by the magnitude
//! of a second-order Butterworth low-pass at `rolloff_hz` times a uniform random factor in
//! [0.5, 1.5]; phases uniform in [0, 2π); scaled to the requested RMS per axis. Why a
//! multisine: its spectrum is known exactly on a frequency grid (a lock-in reads the error per
//! frequency) and its derivatives are analytic (C^∞), as a flatness controller needs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Trajectory, TrajectoryError};

/// How a random multisine is built.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineSpec {
    /// Noise seed (ChaCha8).
    pub seed: u64,
    /// Lowest component [Hz].
    pub f_min_hz: f64,
    /// Highest component [Hz].
    pub f_max_hz: f64,
    /// Frequency grid step; 1/f_step is the period [Hz].
    pub f_step_hz: f64,
    /// Corner of the shaping low-pass [Hz].
    pub rolloff_hz: f64,
    /// RMS per axis [m or rad]; its length is the number of axes.
    pub rms: Vec<f64>,
    /// Duration of the set-point program [s].
    pub duration_s: f64,
}

/// Random-phase multisine per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomMultisine {
    frequencies: Vec<f64>,
    /// Amplitude per axis and component [m or rad].
    amplitudes: Vec<Vec<f64>>,
    /// Phase per axis and component [rad].
    phases: Vec<Vec<f64>>,
    duration_s: f64,
}

fn bad(field: &'static str, value: f64, reason: &'static str) -> TrajectoryError {
    TrajectoryError::InvalidParam {
        trajectory: "random multisine",
        field,
        value,
        reason,
    }
}

impl RandomMultisine {
    /// Build from `spec`: 0 < f_min ≤ f_max, f_step, rolloff, duration > 0, RMS ≥ 0.
    pub fn new(s: &MultisineSpec) -> Result<Self, TrajectoryError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        for (field, v) in [
            ("f_min_hz", s.f_min_hz),
            ("f_step_hz", s.f_step_hz),
            ("rolloff_hz", s.rolloff_hz),
            ("duration_s", s.duration_s),
        ] {
            if !pos(v) {
                return Err(bad(field, v, "must be finite and > 0"));
            }
        }
        if !(s.f_max_hz.is_finite() && s.f_max_hz >= s.f_min_hz) {
            return Err(bad("f_max_hz", s.f_max_hz, "must be ≥ f_min_hz"));
        }
        if let Some(r) = s.rms.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
            return Err(bad("rms", *r, "must be finite and ≥ 0"));
        }
        let n = ((s.f_max_hz - s.f_min_hz) / s.f_step_hz + 1e-9).floor() as usize + 1;
        if n > 100_000 {
            return Err(bad(
                "f_step_hz",
                s.f_step_hz,
                "gives more than 100000 components",
            ));
        }
        let frequencies: Vec<f64> = (0..n)
            .map(|k| s.f_min_hz + k as f64 * s.f_step_hz)
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let (mut amplitudes, mut phases) = (Vec::new(), Vec::new());
        for &rms in &s.rms {
            // Axis-major draws (amplitudes, then phases): a fixed order keeps seeds stable.
            let raw: Vec<f64> = frequencies
                .iter()
                .map(|f| {
                    let shape = 1.0 / (1.0 + (f / s.rolloff_hz).powi(4)).sqrt();
                    shape * rng.gen_range(0.5..1.5)
                })
                .collect();
            let rms_raw = (raw.iter().map(|a| a * a).sum::<f64>() / 2.0).sqrt();
            amplitudes.push(raw.iter().map(|a| a * rms / rms_raw).collect());
            phases.push(
                (0..n)
                    .map(|_| rng.gen_range(0.0..std::f64::consts::TAU))
                    .collect(),
            );
        }
        Ok(RandomMultisine {
            frequencies,
            amplitudes,
            phases,
            duration_s: s.duration_s,
        })
    }

    /// The component frequencies [Hz].
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// Amplitude of component `k` of `axis` [m or rad].
    pub fn amplitude(&self, axis: usize, k: usize) -> f64 {
        self.amplitudes[axis][k]
    }

    /// Value and first three time derivatives of `axis` at `t_s` [unit, unit/s, unit/s², unit/s³].
    pub fn derivatives(&self, axis: usize, t_s: f64) -> [f64; 4] {
        let mut m = [0.0; 4];
        for ((f, a), p) in self
            .frequencies
            .iter()
            .zip(&self.amplitudes[axis])
            .zip(&self.phases[axis])
        {
            if *a == 0.0 {
                continue;
            }
            let om = std::f64::consts::TAU * f;
            let (s, c) = (om * t_s + p).sin_cos();
            m[0] += a * s;
            m[1] += a * om * c;
            m[2] -= a * om * om * s;
            m[3] -= a * om.powi(3) * c;
        }
        m
    }
}

impl Trajectory for RandomMultisine {
    fn dim(&self) -> usize {
        self.amplitudes.len()
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
    fn setpoint(&self, t_s: f64) -> Vec<f64> {
        let t = t_s.clamp(0.0, self.duration_s);
        (0..self.dim()).map(|a| self.derivatives(a, t)[0]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> MultisineSpec {
        MultisineSpec {
            seed: 9,
            f_min_hz: 0.5,
            f_max_hz: 20.0,
            f_step_hz: 0.5,
            rolloff_hz: 10.0,
            rms: vec![3e-6, 0.0],
            duration_s: 4.0,
        }
    }

    #[test]
    fn rms_band_and_derivatives_are_what_was_asked() {
        let r = RandomMultisine::new(&spec()).unwrap();
        assert_eq!(r.frequencies().len(), 40);
        assert_eq!(r.dim(), 2);
        // RMS over one whole period (1 / f_step = 2 s).
        let n = 20_000;
        let ms = (0..n)
            .map(|k| r.setpoint(k as f64 * 2.0 / n as f64)[0].powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((ms.sqrt() / 3e-6 - 1.0).abs() < 1e-6, "{}", ms.sqrt());
        assert_eq!(r.setpoint(1.3)[1], 0.0);
        // Derivatives against central differences.
        let h = 1e-6;
        let d = r.derivatives(0, 1.1);
        let num = (r.derivatives(0, 1.1 + h)[0] - r.derivatives(0, 1.1 - h)[0]) / (2.0 * h);
        assert!(
            (num - d[1]).abs() < 1e-6 * d[1].abs().max(1e-4),
            "{num} vs {}",
            d[1]
        );
        // Held after the end; the same seed gives the same signal.
        assert_eq!(r.setpoint(10.0), r.setpoint(4.0));
        assert_eq!(r, RandomMultisine::new(&spec()).unwrap());
    }

    #[test]
    fn bad_specs_name_the_field() {
        let e = RandomMultisine::new(&MultisineSpec {
            f_max_hz: 0.1,
            ..spec()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("f_max_hz"), "{e}");
        let e = RandomMultisine::new(&MultisineSpec {
            rms: vec![f64::NAN],
            ..spec()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("rms"), "{e}");
    }
}
