//! Iterative learning control (ILC) for a repeated motion, the idea behind PI's dynamic
//! digital linearisation: after trial j the feedforward table u_j is corrected from the
//! recorded tracking error e_j,
//!
//!   u_{j+1} = Q · (u_j + γ · S_ℓ · e_j),
//!
//! where S_ℓ advances the error by ℓ samples (the lead that compensates the loop's delay, so
//! that a correction acts where the error will appear), γ is the learning gain [-] and Q is a
//! zero-phase Gaussian low-pass. Q keeps the learning out of the band where the design model
//! is wrong (flexure modes, the loop's computation delay) and averages out what is not
//! repeatable (probe noise): only the repeatable part of the error is learned.
//!
//! One law serves every axis and stage; the table and the error are in the unit of the
//! reference the table is added to (e.g. m). Convergence of a law on a model is checked in
//! `ilc_lifted`.

use std::f64::consts::PI;

/// ILC failures; the message names the quantity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IlcError {
    /// A setting or input is out of range.
    #[error("learning control: {0}")]
    Invalid(String),
    /// The law does not converge on the design model.
    #[error("learning control does not converge: {0}")]
    Divergent(String),
}

/// Settings of a learning law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlcSettings {
    /// Learning gain γ [-] (per unit of the model's gain at the lead).
    pub gain: f64,
    /// Lead ℓ [samples].
    pub lead: usize,
    /// −3 dB frequency of the Q filter [Hz]; None = no Q filter (Q = I).
    pub q_cutoff_hz: Option<f64>,
    /// Trial sample period [s].
    pub dt: f64,
}

/// A learning law u_{j+1} = Q (u_j + γ S_ℓ e_j).
#[derive(Debug, Clone, PartialEq)]
pub struct IlcLaw {
    gain: f64,
    lead: usize,
    /// Q's kernel from its centre outwards: q[0] is the centre tap, q[i] the tap at ±i.
    q: Vec<f64>,
}

/// Longest Q kernel half-width accepted [samples]: a cut-off below dt-rate / 10⁵ is a mistake
/// and must not size an allocation.
const MAX_Q_HALF_WIDTH: usize = 100_000;

/// Half kernel of a unit-DC Gaussian low-pass with −3 dB at `cutoff_hz` [Hz] for period `dt`
/// [s], truncated at ±4σ. All taps are positive and sum to one, so |Q(ω)| ≤ 1 at every
/// frequency and the lifted Q has 2-norm ≤ 1: Q never amplifies, which the convergence bound
/// relies on.
pub fn gaussian_q(cutoff_hz: f64, dt: f64) -> Result<Vec<f64>, IlcError> {
    if !(cutoff_hz.is_finite() && dt.is_finite() && cutoff_hz > 0.0 && dt > 0.0) {
        return Err(IlcError::Invalid(format!(
            "Q cut-off {cutoff_hz} Hz and period {dt} s must be positive"
        )));
    }
    if cutoff_hz >= 0.5 / dt {
        return Err(IlcError::Invalid(format!(
            "Q cut-off {cutoff_hz} Hz must be below Nyquist {} Hz",
            0.5 / dt
        )));
    }
    // |G(f)| = exp(−(2π f σ)²/2) = 1/√2 at the cut-off → σ = √(ln 2)/(2π f_c) [s].
    let sigma = (2f64.ln()).sqrt() / (2.0 * PI * cutoff_hz) / dt;
    let half = (4.0 * sigma).ceil();
    if half > MAX_Q_HALF_WIDTH as f64 {
        return Err(IlcError::Invalid(format!(
            "Q cut-off {cutoff_hz} Hz needs a kernel of ±{half} samples (limit ±{MAX_Q_HALF_WIDTH})"
        )));
    }
    let half = half as usize;
    let mut q: Vec<f64> = (0..=half)
        .map(|i| (-0.5 * (i as f64 / sigma).powi(2)).exp())
        .collect();
    let sum = q[0] + 2.0 * q[1..].iter().sum::<f64>();
    q.iter_mut().for_each(|x| *x /= sum);
    Ok(q)
}

impl IlcLaw {
    /// A law from `s`.
    pub fn new(s: &IlcSettings) -> Result<Self, IlcError> {
        if !(s.gain.is_finite() && s.gain > 0.0) {
            return Err(IlcError::Invalid(format!(
                "learning gain {} must be positive",
                s.gain
            )));
        }
        let q = match s.q_cutoff_hz {
            Some(fc) => gaussian_q(fc, s.dt)?,
            None => vec![1.0],
        };
        Ok(IlcLaw {
            gain: s.gain,
            lead: s.lead,
            q,
        })
    }

    /// Learning gain γ [-].
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Lead ℓ [samples].
    pub fn lead(&self) -> usize {
        self.lead
    }

    /// Q's half kernel (centre first).
    pub fn q_kernel(&self) -> &[f64] {
        &self.q
    }

    /// Q·x with zero continuation beyond the trial: the table fades to zero at the ends
    /// rather than being extrapolated, and Q's lifted norm stays ≤ 1.
    pub fn apply_q(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len() as isize;
        let m = self.q.len() as isize - 1;
        (0..n)
            .map(|k| {
                let lo = (k - m).max(0);
                let hi = (k + m).min(n - 1);
                (lo..=hi)
                    .map(|i| self.q[(i - k).unsigned_abs()] * x[i as usize])
                    .sum()
            })
            .collect()
    }

    /// The next table from table `u` and the error `e` of the trial that played it (same
    /// length, finite).
    pub fn update(&self, u: &[f64], e: &[f64]) -> Result<Vec<f64>, IlcError> {
        if u.len() != e.len() {
            return Err(IlcError::Invalid(format!(
                "table has {} samples but the error {}",
                u.len(),
                e.len()
            )));
        }
        for (name, x) in [("table", u), ("error", e)] {
            if let Some(k) = x.iter().position(|v| !v.is_finite()) {
                return Err(IlcError::Invalid(format!(
                    "{name}[{k}] = {} is not finite",
                    x[k]
                )));
            }
        }
        let n = u.len();
        let corrected: Vec<f64> = (0..n)
            .map(|k| {
                u[k] + if k + self.lead < n {
                    self.gain * e[k + self.lead]
                } else {
                    0.0
                }
            })
            .collect();
        Ok(self.apply_q(&corrected))
    }
}
