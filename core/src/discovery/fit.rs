//! Discovery's fits: [`crate::numeric::levenberg_marquardt`] with a forward-difference
//! Jacobian and bounds by clamping, and 95 % intervals from the covariance σ²(JᵀJ)⁻¹ inflated for correlated
//! residuals by n/n_eff, n_eff = n/τ with τ the residual's integrated autocorrelation time
//! from batch means ([`n_eff`]).

use nalgebra::DMatrix;

use crate::numeric::levenberg_marquardt as lm;

/// A residual function: parameters → stacked weighted residuals, `None` if not simulable.
pub type ResidualFn<'a> = dyn Fn(&[f64]) -> Option<Vec<f64>> + 'a;

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Parameters.
    pub params: Vec<f64>,
    /// Sum of squared residuals at `params`.
    pub sse: f64,
    /// Half-widths of the 95 % intervals (same order as `params`); infinite where the data
    /// do not determine the parameter (a singular JᵀJ).
    pub ci_half: Vec<f64>,
    /// Covariance of the parameters [their units squared], inflated by n/n_eff; `None` where
    /// JᵀJ is singular.
    pub cov: Option<DMatrix<f64>>,
}

/// Lag-1 autocorrelation of a residual (clamped to [0, 0.999]).
pub fn lag1(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 3 {
        return 0.0;
    }
    let m = r.iter().sum::<f64>() / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        den += (r[i] - m).powi(2);
        if i > 0 {
            num += (r[i] - m) * (r[i - 1] - m);
        }
    }
    if den <= 0.0 {
        return 0.0;
    }
    (num / den).clamp(0.0, 0.999)
}

/// Effective sample size n/τ of a correlated residual [-], in [2, n]: τ, the integrated
/// autocorrelation time, from non-overlapping batch means (⌈√n⌉ samples per batch:
/// τ ≈ b·var(batch means)/var(r)); the lag-1 form n(1 − ρ₁)/(1 + ρ₁) below 4 batches.
///
/// Why not the lag-1 form throughout: it is exact for an AR(1) residual only. A smooth
/// residual — an effect not yet in the model, a circle's misfit — has ρ₁ → 1 at 1 kHz and
/// the lag-1 form gives the floor of 2 samples however many cycles the record holds; every
/// candidate's held-out ΔBIC is then ≈ 2·ln(ratio), so with two effects hidden the first one
/// (a VCM current limit taking 96.5 % of the held-out SSE) scored −6.5 against the −10
/// needed, and neither was named. Batch means count the record's independent stretches.
pub fn n_eff(r: &[f64]) -> f64 {
    let n = r.len();
    let b = (n as f64).sqrt().ceil() as usize;
    let batches = if b > 0 { n / b } else { 0 };
    if batches >= 4 {
        let m = r.iter().sum::<f64>() / n as f64;
        let var = r.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64;
        let var_means = r
            .chunks_exact(b)
            .map(|c| (c.iter().sum::<f64>() / b as f64 - m).powi(2))
            .sum::<f64>()
            / batches as f64;
        if var > 0.0 && var_means > 0.0 {
            return (n as f64 * var / (b as f64 * var_means)).clamp(2.0, n as f64);
        }
    }
    let rho = lag1(r);
    (r.len() as f64 * (1.0 - rho) / (1.0 + rho)).max(2.0)
}

/// Discovery's tuning: forward differences of 10⁻⁴·scale that turn back at an upper bound, a
/// failed evaluation zeroes its column, and the covariance uses the Jacobian of the last
/// significant step.
const OPTIONS: lm::Options = lm::Options {
    max_iterations: 0,
    max_tries: 8,
    damping_floor: lm::DampingFloor::Added(1e-12),
    lambda_down: 5.0,
    lambda_min: 1e-9,
    lambda_up: 10.0,
    tolerance: 1e-7,
    difference: lm::Difference::Forward(lm::Step::Scaled(1e-4)),
    on_failed_evaluation: lm::OnFailedEvaluation::ZeroColumn,
    final_jacobian: lm::FinalJacobian::LastSignificant,
};

/// Minimise ‖f(p)‖² from `p0`. `scale` is each parameter's typical size (the Jacobian step is
/// 1e-4·scale); `bounds` clamp each parameter. Returns `None` if `f(p0)` fails.
pub fn levenberg_marquardt(
    f: &ResidualFn,
    p0: &[f64],
    scale: &[f64],
    bounds: &[(f64, f64)],
    max_iter: usize,
) -> Option<Fit> {
    let options = lm::Options {
        max_iterations: max_iter,
        ..OPTIONS
    };
    let m = lm::minimise(f, p0, scale, Some(bounds), &options).ok()?;
    let np = p0.len();
    // Covariance in scaled coordinates, then back.
    let n = m.residuals.len() as f64;
    let dof = (n - np as f64).max(1.0);
    let sigma2 = m.sse / dof * (n / n_eff(&m.residuals));
    let cov = m
        .inverse_jtj()
        .map(|c| DMatrix::from_fn(np, np, |i, j| c[(i, j)] * sigma2 * scale[i] * scale[j]));
    let ci_half = match &cov {
        Some(c) => (0..np).map(|k| 1.96 * c[(k, k)].max(0.0).sqrt()).collect(),
        None => vec![f64::INFINITY; np],
    };
    Some(Fit {
        params: m.params,
        sse: m.sse,
        ci_half,
        cov,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exponential_and_its_interval_covers_the_truth() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        // Deterministic pseudo-noise (±0.01) so the test cannot drift with an RNG crate.
        let noise = |i: usize| 0.01 * (((i * 7919) % 200) as f64 / 100.0 - 1.0);
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 2.0 * (1.0 - (-t / 1.5).exp()) + noise(i))
            .collect();
        let f = |p: &[f64]| {
            Some(
                t.iter()
                    .zip(&y)
                    .map(|(t, y)| y - p[0] * (1.0 - (-t / p[1]).exp()))
                    .collect(),
            )
        };
        let fit = levenberg_marquardt(
            &f,
            &[1.0, 0.5],
            &[1.0, 1.0],
            &[(-10.0, 10.0), (0.01, 100.0)],
            50,
        )
        .unwrap();
        assert!((fit.params[0] - 2.0).abs() < 0.02, "{:?}", fit.params);
        assert!((fit.params[1] - 1.5).abs() < 0.05, "{:?}", fit.params);
        assert!(fit.ci_half[0] > 0.0 && fit.ci_half[0] < 0.05);
    }

    /// White noise keeps its n, an AR(1) residual its n(1 − ρ)/(1 + ρ), a smooth periodic one
    /// about one sample per batch rather than the lag-1 form's floor of 2.
    #[test]
    fn effective_sample_size_of_white_ar1_and_smooth_residuals() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 40_000;
        let white: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
        let ne = n_eff(&white);
        assert!((ne / n as f64 - 1.0).abs() < 0.25, "white: {ne}");
        let rho = 0.9;
        let mut x = 0.0;
        let ar: Vec<f64> = white
            .iter()
            .map(|e| {
                x = rho * x + e;
                x
            })
            .collect();
        let want = n as f64 * (1.0 - rho) / (1.0 + rho);
        let ne = n_eff(&ar);
        assert!((ne / want - 1.0).abs() < 0.3, "AR(1): {ne} vs {want:.0}");
        // 16 cycles of a sine over 4000 samples: lag-1 ρ = 0.9994, its form says 2.
        let sine: Vec<f64> = (0..4000)
            .map(|i| (2.0 * std::f64::consts::PI * 16.0 * i as f64 / 4000.0).sin())
            .collect();
        assert!(lag1(&sine) > 0.99);
        let ne = n_eff(&sine);
        assert!((30.0..=100.0).contains(&ne), "sine: {ne}");
    }
}
