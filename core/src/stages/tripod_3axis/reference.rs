//! References for the flatness controller: the flat output y = x = (z, θx, θy) and its first
//! three derivatives, which the control law (Eqs. 30–33) needs. Paper 001 §6: "continuity of
//! the reference signal up to the third derivative".
//!
//! Analytic references ([`crate::trajectory::tanh_steps::TanhSteps`], Eq. 43, and
//! [`super::random_reference::BandLimitedRandom`]) give exact derivatives. A reference known
//! only by samples (a setpoint stream, a recorded file) is **never differentiated
//! numerically**: it always goes through a C³ smoother — a fourth-order critically damped
//! filter whose states are y, ẏ, ÿ, y⃛ — and is first checked for non-C³ content. With
//! [`NonSmoothPolicy::Reject`] such a reference is refused with the place of the first
//! offending sample; with [`NonSmoothPolicy::Smooth`] it is accepted with a warning.
//!
//! The check: a signal whose spectrum ends below f_max has |y⁗| ≤ (2π f_max)⁴·(its peak-to-peak),
//! while a jump of size J in the m-th derivative (m ≤ 3) makes the fourth difference
//! |Δ⁴y| ≈ J·δt^m, i.e. |Δ⁴y|/δt⁴ ≈ J/δt^{4−m}, far above that bound at any usual sample time.

use nalgebra::{Matrix4, Vector3, Vector4};

use super::TripodError;
use crate::trajectory::tanh_steps::TanhSteps;

/// The flat output and its first three derivatives [SI: m, rad and their time derivatives].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefSample {
    /// y.
    pub y: Vector3<f64>,
    /// ẏ.
    pub yd: Vector3<f64>,
    /// ÿ.
    pub ydd: Vector3<f64>,
    /// y⃛.
    pub yddd: Vector3<f64>,
}

impl RefSample {
    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        [self.y, self.yd, self.ydd, self.yddd]
            .iter()
            .all(|v| v.iter().all(|c| c.is_finite()))
    }
}

/// A reference the flatness controller can follow: a pure function of time.
pub trait FlatReference {
    /// Reference and derivatives at `t_s` [s].
    fn sample(&self, t_s: f64) -> RefSample;
    /// Time after which it no longer changes [s].
    fn duration_s(&self) -> f64;
}

impl FlatReference for TanhSteps {
    /// Components 0, 1, 2 are z, θx, θy; missing ones are 0, extra ones ignored.
    fn sample(&self, t_s: f64) -> RefSample {
        let d = self.derivatives(t_s);
        let v = |k: usize| Vector3::from_fn(|i, _| d[k].get(i).copied().unwrap_or(0.0));
        RefSample {
            y: v(0),
            yd: v(1),
            ydd: v(2),
            yddd: v(3),
        }
    }

    fn duration_s(&self) -> f64 {
        crate::trajectory::Trajectory::duration_s(self)
    }
}

/// Fourth-order critically damped filter 1/(1 + s/ω)⁴ per component, exactly discretised
/// (zero-order hold on its input); its states are the output and three derivatives, so the
/// output is C³ whatever the input.
#[derive(Debug, Clone, PartialEq)]
pub struct C3Smoother {
    phi: Matrix4<f64>,
    gamma: Vector4<f64>,
    states: [Vector4<f64>; 3],
}

impl C3Smoother {
    /// Smoother of bandwidth `bandwidth_hz` (each pole at −2π·bandwidth) [Hz] at step `dt_s`
    /// [s].
    pub fn new(bandwidth_hz: f64, dt_s: f64) -> Result<Self, TripodError> {
        if !(bandwidth_hz.is_finite() && bandwidth_hz > 0.0 && dt_s.is_finite() && dt_s > 0.0) {
            return Err(TripodError::Reference(format!(
                "smoother bandwidth {bandwidth_hz} Hz and step {dt_s} s must be finite and > 0"
            )));
        }
        let w = 2.0 * std::f64::consts::PI * bandwidth_hz;
        // y⁗ = w⁴(u − y) − 4w³y⃛ − 6w²ÿ − 4wẏ in companion form.
        let mut a = nalgebra::SMatrix::<f64, 5, 5>::zeros();
        a[(0, 1)] = 1.0;
        a[(1, 2)] = 1.0;
        a[(2, 3)] = 1.0;
        a[(3, 0)] = -w.powi(4);
        a[(3, 1)] = -4.0 * w.powi(3);
        a[(3, 2)] = -6.0 * w * w;
        a[(3, 3)] = -4.0 * w;
        a[(3, 4)] = w.powi(4);
        let e = (a * dt_s).exp();
        Ok(C3Smoother {
            phi: e.fixed_view::<4, 4>(0, 0).into_owned(),
            gamma: e.fixed_view::<4, 1>(0, 4).into_owned(),
            states: [Vector4::zeros(); 3],
        })
    }

    /// Rest at `u` (no start transient).
    pub fn preset(&mut self, u: &Vector3<f64>) {
        for i in 0..3 {
            self.states[i] = Vector4::new(u[i], 0.0, 0.0, 0.0);
        }
    }

    /// The present output and derivatives.
    pub fn current(&self) -> RefSample {
        let c = |k: usize| Vector3::new(self.states[0][k], self.states[1][k], self.states[2][k]);
        RefSample {
            y: c(0),
            yd: c(1),
            ydd: c(2),
            yddd: c(3),
        }
    }

    /// Advance one step with input `u` held; returns the output at the end of the step.
    pub fn update(&mut self, u: &Vector3<f64>) -> RefSample {
        for i in 0..3 {
            self.states[i] = self.phi * self.states[i] + self.gamma * u[i];
        }
        self.current()
    }
}

/// The first sample at which a sampled reference is not C³ within its band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonSmooth {
    /// Sample index (of the last of the five samples of the offending fourth difference).
    pub index: usize,
    /// Its time [s].
    pub t_s: f64,
    /// Component (0 z, 1 θx, 2 θy).
    pub component: usize,
    /// |Δ⁴y|/δt⁴ over the bound (2π f_max)⁴·peak-to-peak [-] (> 1).
    pub excess: f64,
}

/// Find the first non-C³ sample of `points` taken every `dt_s` [s] for a band up to
/// `max_frequency_hz` [Hz]; None if the samples are smooth within that band.
pub fn find_non_c3(points: &[Vector3<f64>], dt_s: f64, max_frequency_hz: f64) -> Option<NonSmooth> {
    let w4 = (2.0 * std::f64::consts::PI * max_frequency_hz).powi(4);
    for c in 0..3 {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[c]), h.max(p[c]))
            });
        let p2p = hi - lo;
        if p2p <= 0.0 {
            continue;
        }
        let bound = w4 * p2p;
        // Padding with the first value makes a start that is not at rest count too.
        let at = |k: isize| {
            if k < 0 {
                points[0][c]
            } else {
                points[k as usize][c]
            }
        };
        for k in 0..points.len() as isize {
            let d4 = at(k) - 4.0 * at(k - 1) + 6.0 * at(k - 2) - 4.0 * at(k - 3) + at(k - 4);
            let excess = d4.abs() / dt_s.powi(4) / bound;
            if excess > 1.0 {
                return Some(NonSmooth {
                    index: k as usize,
                    t_s: k as f64 * dt_s,
                    component: c,
                    excess,
                });
            }
        }
    }
    None
}

/// What to do with a sampled reference that is not C³.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonSmoothPolicy {
    /// Refuse it, naming the first offending sample.
    Reject,
    /// Accept it through the C³ smoother, with a warning.
    Smooth,
}

/// A reference known by samples every `dt` seconds, made C³ by the smoother.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledReference {
    samples: Vec<RefSample>,
    dt_s: f64,
    /// Warnings raised while building it (non-C³ input that was smoothed).
    pub warnings: Vec<String>,
}

impl SampledReference {
    /// From `points` (z, θx, θy) every `dt_s` [s], starting at rest at the first point.
    /// `smoother_hz` [Hz] is the smoother bandwidth, `max_frequency_hz` [Hz] the band the check
    /// allows (the model's validity: below the first resonance).
    pub fn new(
        points: &[Vector3<f64>],
        dt_s: f64,
        policy: NonSmoothPolicy,
        smoother_hz: f64,
        max_frequency_hz: f64,
    ) -> Result<Self, TripodError> {
        if points.is_empty() {
            return Err(TripodError::Reference("no samples".into()));
        }
        if let Some(k) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(TripodError::Reference(format!(
                "sample {k} (t = {} s) is not finite",
                k as f64 * dt_s
            )));
        }
        let mut warnings = Vec::new();
        if let Some(ns) = find_non_c3(points, dt_s, max_frequency_hz) {
            let what = format!(
                "component {} is not C³-continuous at sample {} (t = {:.6} s): its fourth \
                 difference is {:.3e}× what a signal band-limited to {} Hz can have",
                ["z", "θx", "θy"][ns.component],
                ns.index,
                ns.t_s,
                ns.excess,
                max_frequency_hz
            );
            match policy {
                NonSmoothPolicy::Reject => return Err(TripodError::Reference(what)),
                NonSmoothPolicy::Smooth => warnings.push(format!(
                    "{what}; passed through the {smoother_hz} Hz C³ smoother instead of being differentiated"
                )),
            }
        }
        let mut s = C3Smoother::new(smoother_hz, dt_s)?;
        s.preset(&points[0]);
        let mut samples = vec![s.current()];
        for p in &points[..points.len() - 1] {
            samples.push(s.update(p));
        }
        Ok(SampledReference {
            samples,
            dt_s,
            warnings,
        })
    }
}

impl FlatReference for SampledReference {
    /// The sample at or before `t_s` (exact at the sample instants).
    fn sample(&self, t_s: f64) -> RefSample {
        let k = if t_s <= 0.0 {
            0
        } else {
            ((t_s / self.dt_s + 1e-9).floor() as usize).min(self.samples.len() - 1)
        };
        self.samples[k]
    }

    fn duration_s(&self) -> f64 {
        (self.samples.len() - 1) as f64 * self.dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-4;

    #[test]
    fn smooth_samples_pass_and_steps_or_kinks_are_found() {
        let tanh = TanhSteps::pyramid(&[25e-6], 2, 5.0, 10.0).unwrap();
        let smooth: Vec<Vector3<f64>> = (0..50_000).map(|k| tanh.sample(k as f64 * DT).y).collect();
        assert_eq!(find_non_c3(&smooth, DT, 50.0), None);
        let mut step = smooth.clone();
        for p in step.iter_mut().skip(20_000) {
            p[0] += 1e-6;
        }
        let ns = find_non_c3(&step, DT, 50.0).unwrap();
        assert_eq!((ns.index, ns.component), (20_000, 0));
        // A ramp that starts with a kink (jump of ẏ) in θx.
        let ramp: Vec<Vector3<f64>> = (0..10_000)
            .map(|k| Vector3::new(0.0, (k as f64 - 3000.0).max(0.0) * DT * 1e-5, 0.0))
            .collect();
        assert_eq!(find_non_c3(&ramp, DT, 50.0).unwrap().component, 1);
    }

    #[test]
    fn reject_names_the_sample_and_smooth_warns_without_spikes() {
        let pts: Vec<Vector3<f64>> = (0..5000)
            .map(|k| Vector3::new(if k >= 1000 { 5e-6 } else { 0.0 }, 0.0, 0.0))
            .collect();
        let e = SampledReference::new(&pts, DT, NonSmoothPolicy::Reject, 50.0, 50.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("sample 1000") && msg.contains("not C³"),
            "{msg}"
        );
        let r = SampledReference::new(&pts, DT, NonSmoothPolicy::Smooth, 50.0, 50.0).unwrap();
        assert_eq!(r.warnings.len(), 1);
        // The smoothed step: jerk bounded by the filter's analytic peak, no spike at the step.
        // For 1/(1 + s/ω)⁴ the step response's jerk peaks at ω³·h·max(τ²e^{−τ}(1 − τ/3)…) <
        // ω³·h; a numerical third derivative of the raw step would be h/δt³ = 5e6 m/s³.
        let w = 2.0 * std::f64::consts::PI * 50.0;
        let max_jerk = (0..5000)
            .map(|k| r.sample(k as f64 * DT).yddd[0].abs())
            .fold(0.0, f64::max);
        assert!(
            max_jerk < w.powi(3) * 5e-6 && max_jerk > 0.1 * w.powi(3) * 5e-6,
            "{max_jerk}"
        );
        let end = r.sample(0.4999);
        assert!((end.y[0] - 5e-6).abs() < 1e-9, "{}", end.y[0]);
        let nan = vec![Vector3::new(f64::NAN, 0.0, 0.0)];
        assert!(SampledReference::new(&nan, DT, NonSmoothPolicy::Smooth, 50.0, 50.0).is_err());
    }

    #[test]
    fn smoother_states_are_consistent_derivatives() {
        let mut s = C3Smoother::new(20.0, DT).unwrap();
        let u = Vector3::new(1e-6, -2e-6, 3e-6);
        let mut prev = s.current();
        for _ in 0..2000 {
            let cur = s.update(&u);
            // Trapezoidal integration of each derivative reproduces the next state, to the
            // trapezoid's (ω·δt)²/12 relative error on the derivative's scale u·ω^(k+1).
            let w = 2.0 * std::f64::consts::PI * 20.0;
            for (k, (a, b, da, db)) in [
                (prev.y, cur.y, prev.yd, cur.yd),
                (prev.yd, cur.yd, prev.ydd, cur.ydd),
                (prev.ydd, cur.ydd, prev.yddd, cur.yddd),
            ]
            .into_iter()
            .enumerate()
            {
                let step = (da + db) * (0.5 * DT);
                let scale = u.norm() * w.powi(k as i32 + 1) * DT;
                assert!((b - a - step).norm() < 1e-4 * scale, "order {k}");
            }
            prev = cur;
        }
        assert!((s.current().y - u).norm() < 1e-6 * u.norm());
    }
}
