//! Band-limited random references for the tracking tests (paper 001 §5.3, Figs. 14–16:
//! "a uniformly distributed random signal with a frequency content limited by a continuous
//! filter").
//!
//! Realised as a random-phase multisine — the periodic equivalent of filtered noise: one
//! component every `f_step` Hz from `f_min` to `f_max`, amplitudes shaped by the magnitude of
//! a second-order Butterworth low-pass at `rolloff_hz` times a uniform random factor in
//! [0.5, 1.5], phases uniform in [0, 2π), scaled to the requested RMS. Why a multisine: its
//! spectrum is known exactly on a frequency grid, so the tracking error can be read per
//! frequency by a lock-in (the error-versus-frequency of Fig. 16), and its derivatives are
//! analytic (C^∞), as the flatness controller needs. It fades in over `fade_s` with the
//! C³ "smootherstep" w(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷, so it starts exactly at rest with zero
//! derivatives up to the third. An offset (the operating point, e.g. mid-stroke: the APA
//! range −20…150 V is not symmetric about rest) fades in with it.

use crate::trajectory::multisine::{MultisineSpec, RandomMultisine};

use super::reference::{FlatReference, RefSample};
use super::TripodError;

/// Random-phase multisine (crate::trajectory::multisine) on z, θx, θy with a C³ fade-in and
/// an operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLimitedRandom {
    /// The multisine on the three axes.
    sine: RandomMultisine,
    /// Operating point [m, rad, rad].
    offset: [f64; 3],
    /// Fade-in time [s].
    fade_s: f64,
    /// Duration [s].
    duration_s: f64,
}

/// How a band-limited random reference is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomSpec {
    /// Noise seed.
    pub seed: u64,
    /// Lowest component [Hz].
    pub f_min_hz: f64,
    /// Highest component [Hz].
    pub f_max_hz: f64,
    /// Frequency grid step; 1/f_step is the period [Hz].
    pub f_step_hz: f64,
    /// Corner of the shaping low-pass [Hz].
    pub rolloff_hz: f64,
    /// RMS of z, θx, θy after the fade-in [m, rad, rad].
    pub rms: [f64; 3],
    /// Operating point the signal oscillates about after the fade-in [m, rad, rad].
    pub offset: [f64; 3],
    /// Fade-in time [s].
    pub fade_s: f64,
    /// Duration [s].
    pub duration_s: f64,
}

/// w(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷ and its first three derivatives, clamped outside [0, 1].
fn smootherstep(tau: f64) -> [f64; 4] {
    if tau <= 0.0 {
        return [0.0; 4];
    }
    if tau >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let t = tau;
    [
        t.powi(4) * (35.0 - 84.0 * t + 70.0 * t * t - 20.0 * t.powi(3)),
        140.0 * t.powi(3) * (1.0 - t).powi(3),
        t * t * (420.0 - 1680.0 * t + 2100.0 * t * t - 840.0 * t.powi(3)),
        t * (840.0 - 5040.0 * t + 8400.0 * t * t - 4200.0 * t.powi(3)),
    ]
}

impl BandLimitedRandom {
    /// Build from `spec`; frequencies must satisfy 0 < f_min ≤ f_max, f_step > 0.
    pub fn new(spec: &RandomSpec) -> Result<Self, TripodError> {
        let s = spec;
        if !(s.fade_s.is_finite() && s.fade_s > 0.0) || s.offset.iter().any(|o| !o.is_finite()) {
            return Err(TripodError::Reference(format!(
                "band-limited random: need fade > 0 and a finite offset (got {s:?})"
            )));
        }
        let sine = RandomMultisine::new(&MultisineSpec {
            seed: s.seed,
            f_min_hz: s.f_min_hz,
            f_max_hz: s.f_max_hz,
            f_step_hz: s.f_step_hz,
            rolloff_hz: s.rolloff_hz,
            rms: s.rms.to_vec(),
            duration_s: s.duration_s,
        })
        .map_err(|e| TripodError::Reference(format!("band-limited random: {e}")))?;
        Ok(BandLimitedRandom {
            sine,
            offset: s.offset,
            fade_s: s.fade_s,
            duration_s: s.duration_s,
        })
    }

    /// The component frequencies [Hz].
    pub fn frequencies(&self) -> &[f64] {
        self.sine.frequencies()
    }

    /// Amplitude of component `k` of `axis` [m or rad].
    pub fn amplitude(&self, axis: usize, k: usize) -> f64 {
        self.sine.amplitude(axis, k)
    }
}

impl FlatReference for BandLimitedRandom {
    fn sample(&self, t_s: f64) -> RefSample {
        let w = smootherstep(t_s / self.fade_s);
        let wd = [
            w[0],
            w[1] / self.fade_s,
            w[2] / self.fade_s.powi(2),
            w[3] / self.fade_s.powi(3),
        ];
        let mut out = RefSample::default();
        for axis in 0..3 {
            // m, ṁ, m̈, m⃛ of offset + multisine.
            let mut m = self.sine.derivatives(axis, t_s);
            m[0] += self.offset[axis];
            // Leibniz: (w·m)^(k).
            out.y[axis] = wd[0] * m[0];
            out.yd[axis] = wd[1] * m[0] + wd[0] * m[1];
            out.ydd[axis] = wd[2] * m[0] + 2.0 * wd[1] * m[1] + wd[0] * m[2];
            out.yddd[axis] = wd[3] * m[0] + 3.0 * wd[2] * m[1] + 3.0 * wd[1] * m[2] + wd[0] * m[3];
        }
        out
    }

    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RandomSpec {
        RandomSpec {
            seed: 4,
            f_min_hz: 1.0,
            f_max_hz: 25.0,
            f_step_hz: 1.0,
            rolloff_hz: 20.0,
            rms: [4e-6, 0.0, 1e-5],
            offset: [0.0; 3],
            fade_s: 1.0,
            duration_s: 6.0,
        }
    }

    #[test]
    fn starts_at_rest_has_the_rms_and_consistent_derivatives() {
        let r = BandLimitedRandom::new(&spec()).unwrap();
        assert_eq!(r.frequencies().len(), 25);
        assert_eq!(r.sample(0.0), RefSample::default());
        // RMS over whole periods after the fade.
        let dt = 1e-4;
        let n = 10_000;
        let ms: f64 = (0..n)
            .map(|k| r.sample(2.0 + k as f64 * dt).y[0].powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((ms.sqrt() / 4e-6 - 1.0).abs() < 1e-6, "{}", ms.sqrt());
        assert_eq!(r.sample(3.0).y[1], 0.0);
        // Central differences of each order, inside and across the fade.
        let h = 1e-5;
        for &t in &[0.3, 0.99, 1.5, 4.2] {
            let (a, b, c) = (r.sample(t - h), r.sample(t), r.sample(t + h));
            for (lo, hi, d, scale) in [
                (a.y, c.y, b.yd, 4e-6 * 160.0),
                (a.yd, c.yd, b.ydd, 4e-6 * 160.0f64.powi(2)),
                (a.ydd, c.ydd, b.yddd, 4e-6 * 160.0f64.powi(3)),
            ] {
                let num = (hi - lo) / (2.0 * h);
                assert!((num[0] - d[0]).abs() < 1e-4 * scale, "t {t}");
            }
        }
        let bad = RandomSpec {
            f_max_hz: 0.5,
            ..spec()
        };
        assert!(BandLimitedRandom::new(&bad).is_err());
        // An offset fades in too: at rest at t = 0, about the offset afterwards.
        let o = BandLimitedRandom::new(&RandomSpec {
            offset: [4e-5, 0.0, 0.0],
            ..spec()
        })
        .unwrap();
        assert_eq!(o.sample(0.0).y[0], 0.0);
        assert!((o.sample(3.0).y[0] - r.sample(3.0).y[0] - 4e-5).abs() < 1e-15);
    }
}
