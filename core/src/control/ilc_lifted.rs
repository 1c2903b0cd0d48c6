//! The lifted-system view of a learning law on a model: over a trial of n samples the model
//! is the lower-triangular Toeplitz matrix P of its impulse response h (h[i] = output i
//! samples after a unit input sample), the law is L = γ·S_ℓ, and the table evolves as
//!
//!   u_{j+1} − u_∞ = Q (I − L P) (u_j − u_∞).
//!
//! The law converges for every initial table iff the spectral radius ρ(Q(I − LP)) < 1, and it
//! converges monotonically (‖u_{j+1} − u_∞‖₂ ≤ λ ‖u_j − u_∞‖₂, same for the increments
//! u_{j+1} − u_j) iff λ = ‖Q(I − LP)‖₂ < 1. The norm is found by power iteration with the
//! Toeplitz products (no n × n matrix), the spectral radius from the dense matrix for short
//! trials; the frequency-domain bound sup_ω |Q(ω)(1 − γ e^{jωℓ} H(ω))| is the long-trial limit.

use nalgebra::DMatrix;

use super::ilc::{IlcError, IlcLaw};

/// Longest trial for the dense spectral radius [samples] (an n³ eigen-decomposition).
pub const MAX_DENSE: usize = 800;

/// Convergence figures of a law on a model over a trial length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    /// λ = ‖Q(I − LP)‖₂ [-]: monotonic if < 1.
    pub norm: f64,
    /// ρ(Q(I − LP)) [-]: convergent if < 1 (computed for trials up to `MAX_DENSE`).
    pub spectral_radius: Option<f64>,
    /// sup over frequency of |Q(ω)(1 − γ e^{jωℓ} H(ω))| [-].
    pub frequency_bound: f64,
}

impl Convergence {
    /// Monotonic convergence in the 2-norm.
    pub fn monotonic(&self) -> bool {
        self.norm < 1.0
    }
}

/// The operator Q(I − LP) of `law` on impulse response `h` over `n` samples.
#[derive(Debug, Clone, Copy)]
pub struct Lifted<'a> {
    h: &'a [f64],
    law: &'a IlcLaw,
    n: usize,
}

impl<'a> Lifted<'a> {
    /// The lifted operator; `h` must be non-empty and finite, `n` positive.
    pub fn new(h: &'a [f64], law: &'a IlcLaw, n: usize) -> Result<Self, IlcError> {
        if h.is_empty() || n == 0 {
            return Err(IlcError::Invalid(format!(
                "impulse response of {} samples over a trial of {n}: both must be non-empty",
                h.len()
            )));
        }
        if let Some(k) = h.iter().position(|v| !v.is_finite()) {
            return Err(IlcError::Invalid(format!(
                "impulse response h[{k}] = {}",
                h[k]
            )));
        }
        Ok(Lifted { h, law, n })
    }

    /// P x (the model's response to the table x over the trial).
    pub fn model(&self, x: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|k| {
                let m = self.h.len().min(k + 1);
                (0..m).map(|i| self.h[i] * x[k - i]).sum()
            })
            .collect()
    }

    fn model_transpose(&self, y: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|j| {
                let m = self.h.len().min(self.n - j);
                (0..m).map(|i| self.h[i] * y[j + i]).sum()
            })
            .collect()
    }

    /// Q(I − LP) x.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let px = self.model(x);
        let (g, l) = (self.law.gain(), self.law.lead());
        let inner: Vec<f64> = (0..self.n)
            .map(|k| x[k] - if k + l < self.n { g * px[k + l] } else { 0.0 })
            .collect();
        self.law.apply_q(&inner)
    }

    /// (Q(I − LP))ᵀ y = (I − Pᵀ Lᵀ) Q y (Q is symmetric).
    pub fn apply_transpose(&self, y: &[f64]) -> Vec<f64> {
        let qy = self.law.apply_q(y);
        let (g, l) = (self.law.gain(), self.law.lead());
        let shifted: Vec<f64> = (0..self.n)
            .map(|i| if i >= l { g * qy[i - l] } else { 0.0 })
            .collect();
        let back = self.model_transpose(&shifted);
        (0..self.n).map(|i| qy[i] - back[i]).collect()
    }

    /// ‖Q(I − LP)‖₂ by `iterations` power iterations on AᵀA (a lower bound that converges to
    /// the norm from below; 200 iterations give 3–4 digits on the models here).
    pub fn norm(&self, iterations: usize) -> f64 {
        // A start vector with every frequency present, so no singular vector is missed.
        let mut v: Vec<f64> = (0..self.n)
            .map(|k| 1.0 + (0.37 * k as f64).sin() + (2.9 * k as f64).cos())
            .collect();
        let mut sigma = 0.0;
        for _ in 0..iterations.max(1) {
            let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if nv == 0.0 {
                return 0.0;
            }
            v.iter_mut().for_each(|x| *x /= nv);
            let av = self.apply(&v);
            sigma = av.iter().map(|x| x * x).sum::<f64>().sqrt();
            v = self.apply_transpose(&av);
        }
        sigma
    }

    /// ρ(Q(I − LP)) from the dense matrix (trials up to `MAX_DENSE` samples).
    pub fn spectral_radius(&self) -> Result<f64, IlcError> {
        if self.n > MAX_DENSE {
            return Err(IlcError::Invalid(format!(
                "dense spectral radius over {} samples (limit {MAX_DENSE})",
                self.n
            )));
        }
        let mut a = DMatrix::zeros(self.n, self.n);
        let mut e = vec![0.0; self.n];
        for j in 0..self.n {
            e[j] = 1.0;
            let col = self.apply(&e);
            e[j] = 0.0;
            a.column_mut(j).copy_from_slice(&col);
        }
        Ok(a.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max))
    }

    /// sup over `points` frequencies in [0, Nyquist] of |Q(ω)(1 − γ e^{jωℓ} H(ω))|.
    pub fn frequency_bound(&self, points: usize) -> f64 {
        frequency_bound(&frequency_response(self.h, points), self.law)
    }

    /// All three figures (the spectral radius when the trial is short enough).
    pub fn convergence(&self) -> Convergence {
        Convergence {
            norm: self.norm(200),
            spectral_radius: self.spectral_radius().ok(),
            frequency_bound: self.frequency_bound(2048),
        }
    }
}

/// H(ω) = Σ h[k] e^{−jωk} (re, im) at `points` + 1 frequencies ω = πp/points, p = 0..=points.
pub fn frequency_response(h: &[f64], points: usize) -> Vec<(f64, f64)> {
    let points = points.max(1);
    (0..=points)
        .map(|p| {
            let w = std::f64::consts::PI * p as f64 / points as f64;
            h.iter().enumerate().fold((0.0, 0.0), |(r, i), (k, c)| {
                (r + c * (w * k as f64).cos(), i - c * (w * k as f64).sin())
            })
        })
        .collect()
}

/// sup over the frequencies of `response` (from `frequency_response`) of
/// |Q(ω)(1 − γ e^{jωℓ} H(ω))|: the long-trial limit of the lifted norm.
pub fn frequency_bound(response: &[(f64, f64)], law: &IlcLaw) -> f64 {
    let q = law.q_kernel();
    let (g, l) = (law.gain(), law.lead() as f64);
    let points = (response.len().max(2) - 1) as f64;
    response
        .iter()
        .enumerate()
        .map(|(p, &(hr, hi))| {
            let w = std::f64::consts::PI * p as f64 / points;
            let qw = q[0]
                + 2.0
                    * q[1..]
                        .iter()
                        .enumerate()
                        .map(|(i, c)| c * (w * (i + 1) as f64).cos())
                        .sum::<f64>();
            // e^{jωℓ} H(ω)
            let (c, s) = ((w * l).cos(), (w * l).sin());
            let (lr, li) = (c * hr - s * hi, c * hi + s * hr);
            qw.abs() * (1.0 - g * lr).hypot(g * li)
        })
        .fold(0.0, f64::max)
}

/// Refuse a law whose lifted iteration on the model is not a contraction over `n` samples:
/// returns the figures when ‖Q(I − LP)‖₂ < 1, a `Divergent` error naming them otherwise.
pub fn check_monotonic(h: &[f64], law: &IlcLaw, n: usize) -> Result<Convergence, IlcError> {
    let lifted = Lifted::new(h, law, n)?;
    let c = Convergence {
        norm: lifted.norm(200),
        spectral_radius: None,
        frequency_bound: lifted.frequency_bound(2048),
    };
    if c.monotonic() {
        Ok(c)
    } else {
        Err(IlcError::Divergent(format!(
            "‖Q(I − LP)‖₂ = {:.4} ≥ 1 over {n} samples (gain {}, lead {})",
            c.norm,
            law.gain(),
            law.lead()
        )))
    }
}
