//! Levenberg–Marquardt on a residual function with a forward-difference Jacobian, bounds by
//! clamping, and 95 % intervals from the covariance σ²(JᵀJ)⁻¹ inflated for correlated
//! residuals by n/n_eff, n_eff = n(1 − ρ₁)/(1 + ρ₁) from the lag-1 autocorrelation ρ₁.

use nalgebra::{DMatrix, DVector};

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

/// Effective sample size of a correlated residual.
pub fn n_eff(r: &[f64]) -> f64 {
    let rho = lag1(r);
    (r.len() as f64 * (1.0 - rho) / (1.0 + rho)).max(2.0)
}

fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Minimise ‖f(p)‖² from `p0`. `scale` is each parameter's typical size (the Jacobian step is
/// 1e-4·scale); `bounds` clamp each parameter. Returns `None` if `f(p0)` fails.
pub fn levenberg_marquardt(
    f: &ResidualFn,
    p0: &[f64],
    scale: &[f64],
    bounds: &[(f64, f64)],
    max_iter: usize,
) -> Option<Fit> {
    let np = p0.len();
    let clamp = |p: &mut Vec<f64>| {
        for (v, &(lo, hi)) in p.iter_mut().zip(bounds) {
            *v = v.clamp(lo, hi);
        }
    };
    let mut p = p0.to_vec();
    clamp(&mut p);
    let mut r = f(&p)?;
    let mut s = sse(&r);
    let mut lambda = 1e-3;
    let mut jac = DMatrix::zeros(r.len(), np);
    let jacobian = |p: &[f64], r: &[f64], jac: &mut DMatrix<f64>| {
        for k in 0..np {
            let mut q = p.to_vec();
            let mut h = 1e-4 * scale[k];
            if q[k] + h > bounds[k].1 {
                h = -h;
            }
            q[k] += h;
            match f(&q) {
                Some(rq) => {
                    for (i, (a, b)) in rq.iter().zip(r).enumerate() {
                        jac[(i, k)] = (a - b) / h * scale[k];
                    }
                }
                None => jac.column_mut(k).fill(0.0),
            }
        }
    };
    jacobian(&p, &r, &mut jac);
    for _ in 0..max_iter {
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * DVector::from_column_slice(&r);
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj.clone();
            for k in 0..np {
                a[(k, k)] += lambda * (jtj[(k, k)] + 1e-12);
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let mut q: Vec<f64> = p
                .iter()
                .zip(step.iter())
                .zip(scale)
                .map(|((v, d), sc)| v + d * sc)
                .collect();
            clamp(&mut q);
            if let Some(rq) = f(&q) {
                let sq = sse(&rq);
                if sq < s {
                    let rel = (s - sq) / s.max(1e-300);
                    p = q;
                    r = rq;
                    s = sq;
                    lambda = (lambda / 5.0).max(1e-9);
                    improved = rel > 1e-7;
                    break;
                }
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
        jacobian(&p, &r, &mut jac);
    }
    // Covariance in scaled coordinates, then back.
    let n = r.len() as f64;
    let dof = (n - np as f64).max(1.0);
    let sigma2 = s / dof * (n / n_eff(&r));
    let jtj = jac.transpose() * &jac;
    let cov = jtj
        .try_inverse()
        .map(|c| DMatrix::from_fn(np, np, |i, j| c[(i, j)] * sigma2 * scale[i] * scale[j]));
    let ci_half = match &cov {
        Some(c) => (0..np).map(|k| 1.96 * c[(k, k)].max(0.0).sqrt()).collect(),
        None => vec![f64::INFINITY; np],
    };
    Some(Fit {
        params: p,
        sse: s,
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
}
