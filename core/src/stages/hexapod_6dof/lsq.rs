//! Small dense nonlinear least squares ([`crate::numeric::levenberg_marquardt`] with a
//! forward-difference Jacobian), for the few-parameter fits of this stage: the valve step fit and the model
//! extensions fitted to the paper's identified transfer matrix.
//!
//! Standard errors are the usual linearised ones, σ̂·√diag((JᵀJ)⁻¹) with σ̂² = RSS/(n − k);
//! the AIC is n·ln(RSS/n) + 2k, for comparing models fitted to the same data.

use super::HexapodError;
use crate::numeric::levenberg_marquardt as lm;

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct LsqFit {
    /// Parameters at the minimum.
    pub params: Vec<f64>,
    /// Linearised standard error of each parameter (NaN if n ≤ k or JᵀJ is singular).
    pub std_errors: Vec<f64>,
    /// Residual sum of squares at the minimum.
    pub rss: f64,
    /// Number of residuals.
    pub n: usize,
    /// Iterations used.
    pub iterations: usize,
}

impl LsqFit {
    /// RMS residual √(RSS/n).
    pub fn rms(&self) -> f64 {
        (self.rss / self.n as f64).sqrt()
    }

    /// Akaike information criterion n·ln(RSS/n) + 2k.
    pub fn aic(&self) -> f64 {
        let n = self.n as f64;
        n * (self.rss / n).max(1e-300).ln() + 2.0 * self.params.len() as f64
    }
}

/// This stage's tuning: forward differences of 10⁻⁷ relative to each parameter (10⁻³ at the
/// least), and the standard errors from a Jacobian evaluated afresh at the optimum.
const OPTIONS: lm::Options = lm::Options {
    max_iterations: 0,
    max_tries: 30,
    damping_floor: lm::DampingFloor::AtLeast(1e-12),
    lambda_down: 3.0,
    lambda_min: 1e-12,
    lambda_up: 4.0,
    tolerance: 1e-14,
    difference: lm::Difference::Forward(lm::Step::Relative {
        factor: 1e-7,
        floor: 1e-3,
    }),
    on_failed_evaluation: lm::OnFailedEvaluation::ZeroColumn,
    final_jacobian: lm::FinalJacobian::AtOptimum,
};

/// Minimise Σ r_i(p)² from `p0`; `what` names the fit in errors. Fails if a residual is not
/// finite at the start or there are fewer residuals than parameters.
pub fn levenberg_marquardt<F: Fn(&[f64]) -> Vec<f64>>(
    what: &str,
    residuals: F,
    p0: &[f64],
    max_iterations: usize,
) -> Result<LsqFit, HexapodError> {
    let r0 = residuals(p0);
    let (n, k) = (r0.len(), p0.len());
    let fail = |message: String| HexapodError::Estimation {
        what: what.into(),
        message,
    };
    if n < k {
        return Err(fail(format!("{n} residuals for {k} parameters")));
    }
    if r0.iter().any(|x| !x.is_finite()) {
        return Err(fail(
            "a residual is not finite at the starting point".into(),
        ));
    }
    let options = lm::Options {
        max_iterations,
        ..OPTIONS
    };
    let f = |p: &[f64]| Some(residuals(p));
    let m = lm::minimise(&f, p0, &vec![1.0; k], None, &options).map_err(|e| fail(e.to_string()))?;
    let cov = m.inverse_jtj();
    let sigma2 = if n > k {
        m.sse / (n - k) as f64
    } else {
        f64::NAN
    };
    let std_errors = (0..k)
        .map(|d| {
            cov.as_ref()
                .map_or(f64::NAN, |c| (sigma2 * c[(d, d)]).max(0.0).sqrt())
        })
        .collect();
    Ok(LsqFit {
        params: m.params,
        std_errors,
        rss: m.sse,
        n,
        iterations: m.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exponential_and_its_error_bars_cover_the_truth() {
        // y = 2·exp(−0.7 t) + small deterministic "noise".
        let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.1).collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 2.0 * (-0.7 * t).exp() + 1e-3 * ((i * 7919 % 13) as f64 - 6.0) / 6.0)
            .collect();
        let f = |p: &[f64]| -> Vec<f64> {
            t.iter()
                .zip(&y)
                .map(|(t, y)| p[0] * (-p[1] * t).exp() - y)
                .collect()
        };
        let fit = levenberg_marquardt("exp", f, &[1.0, 0.1], 100).unwrap();
        assert!(
            (fit.params[0] - 2.0).abs() < 3.0 * fit.std_errors[0] + 1e-9,
            "{fit:?}"
        );
        assert!(
            (fit.params[1] - 0.7).abs() < 3.0 * fit.std_errors[1] + 1e-9,
            "{fit:?}"
        );
        assert!(fit.rms() < 1e-3 && fit.aic() < 0.0);
        assert!(levenberg_marquardt("x", |_p: &[f64]| vec![1.0], &[0.0, 0.0], 5).is_err());
    }
}
