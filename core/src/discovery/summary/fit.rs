//! The fitting machinery of the summary-data mode: weighted residuals, Levenberg–Marquardt
//! (central-difference Jacobian) in scaled coordinates, and one candidate's fit with its
//! intervals and admissibility (physical range, identifiability).

use std::collections::BTreeMap;

use super::{CandidateFit, Noise, SummaryProblem};
use crate::numeric::levenberg_marquardt as lm;

pub(super) struct Ctx<'p, 'a> {
    pub(super) p: &'p SummaryProblem<'a>,
    pub(super) train: Vec<usize>,
    pub(super) held: Vec<usize>,
}

impl Ctx<'_, '_> {
    pub(super) fn predict(&self, params: &[f64]) -> Option<Vec<f64>> {
        let y = (self.p.predict)(params).ok()?;
        (y.len() == self.p.measurements.len() && y.iter().all(|v| v.is_finite())).then_some(y)
    }

    pub(super) fn normalised(&self, y: &[f64], idx: &[usize]) -> Vec<f64> {
        idx.iter()
            .map(|&i| {
                let m = &self.p.measurements[i];
                (m.value - y[i]) / m.sigma
            })
            .collect()
    }

    pub(super) fn criteria(&self, chi2: f64, k: usize) -> (f64, f64) {
        let n = self.train.len() as f64;
        let m2ll = match self.p.noise {
            Noise::Stated => chi2,
            Noise::CommonScale => n * (chi2 / n).max(1e-300).ln(),
        };
        (m2ll + 2.0 * k as f64, m2ll + k as f64 * n.ln())
    }
}

pub(super) fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|x| x * x).sum::<f64>() / r.len().max(1) as f64).sqrt()
}

/// Weighted residuals at scaled coordinates x of the free parameters (x = (p − p₀)/scale).
fn residual_at(c: &Ctx, base: &[f64], free: &[usize], x: &[f64]) -> Option<Vec<f64>> {
    let mut p = base.to_vec();
    for (k, &i) in free.iter().enumerate() {
        p[i] = base[i] + x[k] * c.p.parameters[i].scale;
    }
    let y = c.predict(&p)?;
    Some(c.normalised(&y, &c.train))
}

/// The summary fits' tuning: central differences of 10⁻⁴ in x, a failed evaluation fails the
/// fit, and the covariance uses a Jacobian evaluated afresh at the optimum.
const OPTIONS: lm::Options = lm::Options {
    max_iterations: 100,
    max_tries: 20,
    damping_floor: lm::DampingFloor::AtLeast(1e-9),
    lambda_down: 3.0,
    lambda_min: 1e-9,
    lambda_up: 4.0,
    tolerance: 1e-12,
    difference: lm::Difference::Central(lm::Step::Scaled(1e-4)),
    on_failed_evaluation: lm::OnFailedEvaluation::Abort,
    final_jacobian: lm::FinalJacobian::AtOptimum,
};

/// Levenberg–Marquardt from x = 0 (the base parameters) in the scaled coordinates x.
fn minimise(c: &Ctx, base: &[f64], free: &[usize]) -> Option<lm::Minimum> {
    let f = |x: &[f64]| residual_at(c, base, free, x);
    let unit = vec![1.0; free.len()];
    lm::minimise(&f, &vec![0.0; free.len()], &unit, None, &OPTIONS).ok()
}

pub(super) fn fit_candidate(
    c: &Ctx,
    accepted: &[usize],
    base: &[f64],
    cand: usize,
) -> CandidateFit {
    let mut free: Vec<usize> = accepted
        .iter()
        .flat_map(|&a| c.p.candidates[a].params.iter().copied())
        .collect();
    free.extend(c.p.candidates[cand].params.iter().copied());
    free.sort_unstable();
    free.dedup();
    let mut out = CandidateFit {
        candidate: cand,
        params: base.to_vec(),
        ci95: BTreeMap::new(),
        chi2: f64::INFINITY,
        bic: f64::INFINITY,
        aic: f64::INFINITY,
        rms_train: f64::INFINITY,
        rms_heldout: None,
        ruled_out: None,
    };
    let Some(m) = minimise(c, base, &free) else {
        out.ruled_out = Some("the model cannot be evaluated along the fit".into());
        return out;
    };
    let (x, chi2) = (&m.params, m.sse);
    for (k, &i) in free.iter().enumerate() {
        out.params[i] = base[i] + x[k] * c.p.parameters[i].scale;
    }
    let n = c.train.len();
    let (aic, bic) = c.criteria(chi2, free.len());
    (out.chi2, out.aic, out.bic) = (chi2, aic, bic);
    out.rms_train = (chi2 / n as f64).sqrt();
    if let Some(y) = c.predict(&out.params) {
        if !c.held.is_empty() {
            out.rms_heldout = Some(rms(&c.normalised(&y, &c.held)));
        }
    }
    // Covariance of x from the whitened Jacobian; inflated by the Birge ratio when the fit is
    // worse than its stated σ (and always scaled under a common unknown σ).
    let cov = m.inverse_jtj();
    let dof = n.saturating_sub(free.len()).max(1) as f64;
    let birge = match c.p.noise {
        Noise::Stated => (chi2 / dof).max(1.0),
        Noise::CommonScale => chi2 / dof,
    };
    match cov {
        Some(cov) if cov.iter().all(|v| v.is_finite()) && n > free.len() => {
            for (k, &i) in free.iter().enumerate() {
                let half = 1.96 * (cov[(k, k)].max(0.0) * birge).sqrt() * c.p.parameters[i].scale;
                out.ci95
                    .insert(i, [out.params[i] - half, out.params[i] + half]);
                let half_scaled = half / c.p.parameters[i].scale;
                if half_scaled > 1e6 * (1.0 + x[k].abs()) {
                    out.ruled_out = Some(format!(
                        "{} is not determined by these measurements",
                        c.p.parameters[i].name
                    ));
                }
            }
        }
        _ => {
            out.ruled_out = Some(format!(
                "{} more parameters than the {n} fitted measurements can determine (JᵀJ singular)",
                free.len()
            ))
        }
    }
    for &i in &c.p.candidates[cand].params {
        let (v, r) = (out.params[i], c.p.parameters[i].range);
        if !(r[0]..=r[1]).contains(&v) && out.ruled_out.is_none() {
            out.ruled_out = Some(format!(
                "its optimum {} = {v:.4e} lies outside the physical range [{:.4e}, {:.4e}]",
                c.p.parameters[i].name, r[0], r[1]
            ));
        }
    }
    out
}
