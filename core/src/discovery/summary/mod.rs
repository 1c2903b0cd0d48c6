//! Summary-data mode: what a model gets wrong when the lab published only scalar
//! measurements (a workspace, natural frequencies, loss percentages, line coefficients, a
//! matrix) instead of time series.
//!
//! The stage supplies its model as a function of a parameter vector (every parameter a named,
//! physical model quantity in SI units, held at its nominal value unless freed) and a list of
//! candidate causes, each an effect-library id (`gain_loss`, `coupling`, `geometry_error`, …)
//! with its component and the parameters it frees. Then, as in the time-series engine
//! (docs/discovery.md, "Method"):
//! 1. the nominal model's misfit is the weighted residual r_i = (y_i − ŷ_i)/σ_i over the
//!    training measurements (stated uncertainties σ_i, or relative weights with one unknown
//!    common scale, [`Noise`]);
//! 2. every candidate not yet accepted is fitted on top of the accepted ones (Levenberg–
//!    Marquardt on the weighted residuals, central-difference Jacobian);
//! 3. candidates whose optimum leaves their physical range, or whose parameters the data
//!    cannot determine (singular JᵀJ), are ruled out with the reason;
//! 4. the best remaining one by BIC is accepted if it lowers the BIC by more than
//!    [`BIC_THRESHOLD`] ("strong" evidence on the Kass–Raftery scale) and, when there are
//!    held-out measurements, does not make their misfit worse (the prediction check); repeat;
//! 5. each accepted cause is reported with its parameters (95 % intervals from the Jacobian)
//!    and the gain: RMS of the normalised misfit before → after, on the held-out measurements
//!    when there are any (predictions the fit never saw), else on the fitted ones.
//!
//! Criteria with stated σ: −2 ln L = χ², AIC = χ² + 2k, BIC = χ² + k ln n. With a common
//! unknown scale the profile likelihood gives −2 ln L = n ln(χ²/n).

mod fit;

use std::collections::BTreeMap;

use fit::{fit_candidate, rms, Ctx};

use super::report::{Cause, Estimate, Gain};

/// BIC decrease required to accept a cause [-] (Kass & Raftery: > 6 is strong evidence).
pub const BIC_THRESHOLD: f64 = 6.0;
/// Candidates whose BIC is within this of the best one cannot be told apart by the data [-].
pub const TIE_BIC: f64 = 2.0;

/// Errors of the summary fit; the message names the model and the measurement or parameter.
#[derive(Debug, thiserror::Error)]
pub enum SummaryError {
    /// The problem is malformed (sizes, σ ≤ 0, unknown parameter index).
    #[error("summary fit of {model}: {message}")]
    Invalid { model: String, message: String },
    /// The model could not be evaluated at the nominal parameters.
    #[error("summary fit of {model}: the model fails at its nominal parameters: {message}")]
    Model { model: String, message: String },
}

/// One scalar measurement, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Name, e.g. "Table 6 workspace x".
    pub name: String,
    /// SI unit of `value` and `sigma`, e.g. "m".
    pub unit: String,
    /// Measured value [unit].
    pub value: f64,
    /// Stated standard uncertainty [unit] (a relative weight under [`Noise::CommonScale`]).
    pub sigma: f64,
    /// Not fitted: predicted from the fitted model to check it.
    pub held_out: bool,
}

impl Measurement {
    /// A fitted measurement.
    pub fn new(name: &str, unit: &str, value: f64, sigma: f64) -> Self {
        Measurement {
            name: name.into(),
            unit: unit.into(),
            value,
            sigma,
            held_out: false,
        }
    }

    /// The same measurement, held out of the fit.
    pub fn held_out(mut self) -> Self {
        self.held_out = true;
        self
    }
}

/// A model parameter that a candidate may free.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name with its SI unit, e.g. "k_pr [N/m]".
    pub name: String,
    /// Nominal value [unit in the name].
    pub nominal: f64,
    /// Typical size of a change, the fit's internal unit [unit in the name].
    pub scale: f64,
    /// Physical range `[low, high]`; an optimum outside rules the candidate out.
    pub range: [f64; 2],
}

/// A candidate physical cause: an effect-library id on a component, freeing parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Effect-library id (report.rs), e.g. `gain_loss`.
    pub id: String,
    /// Where: URDF/params names.
    pub component: String,
    /// Finer attribution (e.g. `dlm_preload`), if any.
    pub attribution: Option<String>,
    /// One sentence: the physical mechanism.
    pub mechanism: String,
    /// Indices into the problem's parameters that this cause frees.
    pub params: Vec<usize>,
}

/// How the stated uncertainties are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Noise {
    /// σ_i are the measurements' standard uncertainties.
    Stated,
    /// σ_i are relative weights; the common scale is unknown and profiled out.
    CommonScale,
}

/// The model: parameter vector (SI, one entry per [`Parameter`]) → predicted measurements.
pub type Model<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, String> + 'a;

/// A summary-data problem.
pub struct SummaryProblem<'a> {
    /// Model id for messages and reports.
    pub model: String,
    /// The measurement vector.
    pub measurements: Vec<Measurement>,
    /// The model's adjustable parameters.
    pub parameters: Vec<Parameter>,
    /// Candidate causes.
    pub candidates: Vec<Candidate>,
    /// How σ is read.
    pub noise: Noise,
    /// The model.
    pub predict: &'a Model<'a>,
}

/// One candidate fitted on top of the already accepted causes.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateFit {
    /// Index into the problem's candidates.
    pub candidate: usize,
    /// All parameters at the optimum (accepted + this candidate free) [SI].
    pub params: Vec<f64>,
    /// 95 % intervals of the free parameters, by parameter index [SI].
    pub ci95: BTreeMap<usize, [f64; 2]>,
    /// χ² of the training measurements [-].
    pub chi2: f64,
    /// BIC of the extended model [-].
    pub bic: f64,
    /// AIC of the extended model [-].
    pub aic: f64,
    /// RMS of the normalised misfit over the training measurements [-].
    pub rms_train: f64,
    /// … over the held-out measurements, if any [-].
    pub rms_heldout: Option<f64>,
    /// Why it was ruled out, if it was.
    pub ruled_out: Option<String>,
}

/// One round of forward selection.
#[derive(Debug, Clone, PartialEq)]
pub struct Round {
    /// BIC of the model before this round [-].
    pub bic_before: f64,
    /// Every candidate tried, best BIC first (ruled-out ones last).
    pub fits: Vec<CandidateFit>,
    /// Index into `fits` of the accepted one.
    pub accepted: Option<usize>,
}

/// Result of the whole selection.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryResult {
    /// Predictions of the nominal model, one per measurement [SI].
    pub nominal_prediction: Vec<f64>,
    /// Predictions of the final model [SI].
    pub final_prediction: Vec<f64>,
    /// Final parameters [SI].
    pub final_params: Vec<f64>,
    /// Normalised misfit RMS of the nominal model: (training, held-out) [-].
    pub rms_before: (f64, Option<f64>),
    /// Same for the final model [-].
    pub rms_after: (f64, Option<f64>),
    /// The selection rounds.
    pub rounds: Vec<Round>,
    /// The named causes in acceptance order.
    pub causes: Vec<Cause>,
}

fn validate(p: &SummaryProblem) -> Result<(), SummaryError> {
    let bad = |message: String| SummaryError::Invalid {
        model: p.model.clone(),
        message,
    };
    for m in &p.measurements {
        if !(m.value.is_finite() && m.sigma.is_finite() && m.sigma > 0.0) {
            return Err(bad(format!(
                "measurement \"{}\" = {} ± {} {} needs a finite value and σ > 0",
                m.name, m.value, m.sigma, m.unit
            )));
        }
    }
    for q in &p.parameters {
        if !(q.nominal.is_finite() && q.scale.is_finite() && q.scale > 0.0) {
            return Err(bad(format!(
                "parameter \"{}\" needs a finite nominal and a scale > 0",
                q.name
            )));
        }
    }
    for c in &p.candidates {
        if let Some(i) = c.params.iter().find(|&&i| i >= p.parameters.len()) {
            return Err(bad(format!(
                "candidate {} on {} frees parameter #{i}, which does not exist",
                c.id, c.component
            )));
        }
    }
    if p.measurements.iter().all(|m| m.held_out) {
        return Err(bad("every measurement is held out: nothing to fit".into()));
    }
    Ok(())
}

/// Forward selection of causes (module doc). Fails if the problem is malformed or the model
/// cannot be evaluated at its nominal parameters.
pub fn select(p: &SummaryProblem) -> Result<SummaryResult, SummaryError> {
    validate(p)?;
    let c = Ctx {
        p,
        train: (0..p.measurements.len())
            .filter(|&i| !p.measurements[i].held_out)
            .collect(),
        held: (0..p.measurements.len())
            .filter(|&i| p.measurements[i].held_out)
            .collect(),
    };
    let nominal: Vec<f64> = p.parameters.iter().map(|q| q.nominal).collect();
    let y0 = (p.predict)(&nominal).map_err(|message| SummaryError::Model {
        model: p.model.clone(),
        message,
    })?;
    if y0.len() != p.measurements.len() {
        return Err(SummaryError::Invalid {
            model: p.model.clone(),
            message: format!(
                "the model predicts {} values for {} measurements",
                y0.len(),
                p.measurements.len()
            ),
        });
    }
    let held_rms = |y: &[f64]| (!c.held.is_empty()).then(|| rms(&c.normalised(y, &c.held)));
    let r0 = c.normalised(&y0, &c.train);
    let rms_before = (rms(&r0), held_rms(&y0));
    let mut bic = c.criteria(r0.iter().map(|v| v * v).sum(), 0).1;
    let (mut params, mut accepted, mut rounds) = (nominal.clone(), Vec::<usize>::new(), Vec::new());
    let (mut rms_now, mut causes) = (rms_before, Vec::new());
    while accepted.len() < p.candidates.len() {
        let mut fits: Vec<CandidateFit> = (0..p.candidates.len())
            .filter(|k| !accepted.contains(k))
            .map(|k| fit_candidate(&c, &accepted, &params, k))
            .collect();
        // Prediction check: a cause that makes the held-out measurements worse is not accepted.
        if let Some(h0) = rms_now.1 {
            for f in fits.iter_mut().filter(|f| f.ruled_out.is_none()) {
                // (with a relative tolerance, so that a cause that leaves them unchanged passes)
                if let Some(h) = f.rms_heldout.filter(|h| *h > h0 * (1.0 + 1e-6) + 1e-12) {
                    f.ruled_out = Some(format!(
                        "prediction check: the held-out misfit RMS rises {h0:.3} → {h:.3} σ"
                    ));
                }
            }
        }
        fits.sort_by(|a, b| {
            (a.ruled_out.is_some(), a.bic)
                .partial_cmp(&(b.ruled_out.is_some(), b.bic))
                .unwrap()
        });
        let best_ok = fits[0].ruled_out.is_none() && fits[0].bic < bic - BIC_THRESHOLD;
        let round = Round {
            bic_before: bic,
            accepted: best_ok.then_some(0),
            fits,
        };
        if !best_ok {
            rounds.push(round);
            break;
        }
        let best = round.fits[0].clone();
        causes.push(to_cause(p, &round, &best, rms_now));
        rms_now = (best.rms_train, best.rms_heldout);
        (bic, params) = (best.bic, best.params.clone());
        accepted.push(best.candidate);
        rounds.push(round);
    }
    // Report every cause's parameters from the final joint fit (all accepted causes free), so
    // a parameter accepted early is not left at the value it had before the others were added.
    if let Some(last) = rounds
        .iter()
        .rev()
        .find_map(|r| r.accepted.map(|a| &r.fits[a]))
    {
        for (cause, &k) in causes.iter_mut().zip(&accepted) {
            for &i in &p.candidates[k].params {
                let ci = last.ci95.get(&i).copied().unwrap_or([f64::NAN; 2]);
                cause.parameters.insert(
                    p.parameters[i].name.clone(),
                    Estimate::new(last.params[i], ci),
                );
            }
        }
    }
    let yf = c.predict(&params).unwrap_or(y0.clone());
    Ok(SummaryResult {
        nominal_prediction: y0,
        final_prediction: yf,
        final_params: params,
        rms_before,
        rms_after: rms_now,
        rounds,
        causes,
    })
}

fn to_cause(
    p: &SummaryProblem,
    round: &Round,
    f: &CandidateFit,
    before: (f64, Option<f64>),
) -> Cause {
    let cand = &p.candidates[f.candidate];
    let parameters = cand
        .params
        .iter()
        .map(|&i| {
            let ci = f.ci95.get(&i).copied().unwrap_or([f64::NAN; 2]);
            (p.parameters[i].name.clone(), Estimate::new(f.params[i], ci))
        })
        .collect();
    let mut evidence = vec![
        cand.mechanism.clone(),
        format!(
            "BIC {:.1} → {:.1} (Δ {:.1}; accepted below −{BIC_THRESHOLD}); χ² of the fitted measurements {:.2}",
            round.bic_before,
            f.bic,
            f.bic - round.bic_before,
            f.chi2
        ),
    ];
    let ties: Vec<String> = round
        .fits
        .iter()
        .skip(1)
        .filter(|g| g.ruled_out.is_none() && g.bic - f.bic < TIE_BIC)
        .map(|g| {
            let k = &p.candidates[g.candidate];
            format!("{} on {}", k.id, k.component)
        })
        .collect();
    if !ties.is_empty() {
        evidence.push(format!(
            "indistinguishable on these measurements (ΔBIC < {TIE_BIC}): {}",
            ties.join(", ")
        ));
    }
    for g in round.fits.iter().filter(|g| g.ruled_out.is_some()) {
        let k = &p.candidates[g.candidate];
        evidence.push(format!(
            "ruled out: {} on {}: {}",
            k.id,
            k.component,
            g.ruled_out.as_deref().unwrap_or("")
        ));
    }
    let gain = match (before.1, f.rms_heldout) {
        (Some(b), Some(a)) => {
            evidence.push(format!(
                "normalised misfit RMS of the fitted measurements {:.3} → {:.3}; gain on the held-out ones",
                before.0, f.rms_train
            ));
            Gain {
                heldout_rms_before: b,
                heldout_rms_after: a,
            }
        }
        _ => {
            evidence.push("no held-out measurement: the gain is on the fitted ones".into());
            Gain {
                heldout_rms_before: before.0,
                heldout_rms_after: f.rms_train,
            }
        }
    };
    Cause {
        id: cand.id.clone(),
        component: cand.component.clone(),
        attribution: cand.attribution.clone(),
        parameters,
        evidence,
        gain,
    }
}

impl SummaryResult {
    /// The fit of candidate `k` in the first round (every candidate alone on the nominal
    /// model), for comparing hypotheses on the same data.
    pub fn first_round_fit(&self, k: usize) -> Option<&CandidateFit> {
        self.rounds.first()?.fits.iter().find(|f| f.candidate == k)
    }
}
