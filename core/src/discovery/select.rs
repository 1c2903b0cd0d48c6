//! The selection loop: fit every candidate on the training part (a short screen from each
//! starting point, then a full Levenberg–Marquardt fit of the shortlist), score on the held-out
//! part with a BIC on the effective sample size (correlated residuals), accept the best if
//! significant and the residual is still above the noise floor, refit all accepted jointly,
//! repeat until nothing significant remains.

use std::collections::BTreeMap;

use super::data::Prepared;
use super::effect::{Effect, Form};
use super::evidence::{residual, sentences, summarise};
use super::fit::{levenberg_marquardt, n_eff};
use super::library::{candidates, Candidate, DataStats};
use super::model::ReplayModel;
use super::report::{Cause, DiscoveryReport, Estimate, Gain};
use super::simulate::{simulate, Signals, Sim};
use super::DiscoveryError;
use crate::timeseries::TimeSeries;

/// Options of a discovery run.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Training part as fractions of the duration (default 0..0.6).
    pub train: (f64, f64),
    /// At most this many causes.
    pub max_causes: usize,
    /// Candidates fully fitted after the screen.
    pub shortlist: usize,
    /// Stop when the held-out RMS is within this factor of the noise floor.
    pub noise_factor: f64,
    /// Required BIC improvement on the held-out part.
    pub bic_threshold: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            train: (0.0, 0.6),
            max_causes: 4,
            shortlist: 6,
            noise_factor: 1.05,
            bic_threshold: 10.0,
        }
    }
}

/// The report and the extended model.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// What was found.
    pub report: DiscoveryReport,
    /// The input model with the accepted effects appended (what `--write-params` writes).
    pub extended: ReplayModel,
}

/// At most this many training samples enter the candidate fits.
pub const FIT_SAMPLES: usize = 100_000;

struct Ctx<'a> {
    model: &'a ReplayModel,
    data: &'a Prepared,
    /// Signals cut at the end of the training part (training fits never need later samples).
    sig_train: Signals,
    /// Training sample indices (subsampled to bound the fit's row count).
    train_idx: Vec<usize>,
}

impl<'a> Ctx<'a> {
    fn new(model: &'a ReplayModel, data: &'a Prepared) -> Self {
        let (a, b) = data.train;
        // Long records: the fits use the first FIT_SAMPLES of the training part (contiguous,
        // so the stateful effects replay correctly); held-out scoring uses all of it.
        let b = b.min(a + FIT_SAMPLES);
        let stride = ((b - a) * model.sensors.len() / 60_000).max(1);
        let sig_train = Signals {
            time: data.sig.time[..b].to_vec(),
            dt_s: data.sig.dt_s,
            cmd: data.sig.cmd.iter().map(|c| c[..b].to_vec()).collect(),
        };
        Ctx {
            model,
            data,
            sig_train,
            train_idx: (a..b).step_by(stride).collect(),
        }
    }

    fn train_residual(&self, effects: &[Effect]) -> Option<Vec<f64>> {
        let sim = simulate(self.model, effects, &self.sig_train)?;
        let mut r = Vec::with_capacity(self.train_idx.len() * sim.meas.len());
        for (s, y) in sim.meas.iter().enumerate() {
            let (m, sg) = (&self.data.meas[s], self.data.sigma[s]);
            r.extend(self.train_idx.iter().map(|&i| (m[i] - y[i]) / sg));
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn full(&self, effects: &[Effect]) -> Option<Sim> {
        simulate(self.model, effects, &self.data.sig)
    }

    /// Noise-normalised held-out residual.
    fn held_residual(&self, sim: &Sim) -> Vec<f64> {
        let (a, b) = self.data.train;
        let n = self.data.sig.time.len();
        let mut r = Vec::new();
        for (s, y) in sim.meas.iter().enumerate() {
            let (m, sg) = (&self.data.meas[s], self.data.sigma[s]);
            r.extend((0..a).chain(b..n).map(|i| (m[i] - y[i]) / sg));
        }
        r
    }
}

fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

fn with(base: &[Effect], e: &Effect, p: &[f64]) -> Vec<Effect> {
    let mut v = base.to_vec();
    let mut e = e.clone();
    e.params = p.to_vec();
    v.push(e);
    v
}

struct Scored {
    cand: Candidate,
    ci_half: Vec<f64>,
    held: Vec<f64>,
    dbic: f64,
}

/// Run discovery of `model` on `ts`. `progress(done, total)` is called as candidates finish.
pub fn discover(
    model: &ReplayModel,
    ts: &TimeSeries,
    opts: &Options,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Outcome, DiscoveryError> {
    model.validate()?;
    let mut data = Prepared::new(model, ts, opts.train)?;
    let fixed = model.effects.clone();
    let nominal = simulate(model, &fixed, &data.sig).ok_or_else(|| DiscoveryError::Model {
        model: model.id.clone(),
        what: "the model with its effects cannot be simulated".into(),
    })?;
    data.estimate_missing_sigma(&residual(&data, &nominal.meas));
    let ctx = Ctx::new(model, &data);
    let mut accepted: Vec<(Candidate, Vec<f64>)> = Vec::new();
    let mut causes: Vec<Cause> = Vec::new();
    let current = |acc: &[(Candidate, Vec<f64>)]| -> Vec<Effect> {
        fixed
            .iter()
            .cloned()
            .chain(acc.iter().map(|(c, _)| c.effect.clone()))
            .collect()
    };
    let mut sim = nominal.clone();
    let before = summarise(model, &data, &residual(&data, &sim.meas), &sim.meas);
    let mut summary = before.clone();
    let (a, b) = data.train;
    for _round in 0..opts.max_causes {
        let held0 = ctx.held_residual(&sim);
        let s0 = sse(&held0);
        if (s0 / held0.len() as f64).sqrt() < opts.noise_factor {
            break;
        }
        let base = current(&accepted);
        let res = residual(&data, &sim.meas);
        let stats = DataStats {
            dt_s: data.sig.dt_s,
            duration_s: data.sig.time[b - 1] - data.sig.time[a],
            cmd: data.sig.cmd.iter().map(|c| &c[a..b]).collect(),
            actuator: sim.actuator.iter().map(|c| &c[a..b]).collect(),
            residual: res.iter().map(|c| &c[a..b]).collect(),
            meas_rms: data
                .meas
                .iter()
                .map(|m| super::diagnostics::rms(&m[a..b]))
                .collect(),
        };
        let cands = candidates(model, &stats, &base);
        let total = cands.len() + opts.shortlist;
        // Screen: two LM iterations from each start.
        let mut screened: Vec<(f64, Candidate)> = Vec::new();
        for (k, c) in cands.into_iter().enumerate() {
            let f = |p: &[f64]| ctx.train_residual(&with(&base, &c.effect, p));
            let mut best: Option<(f64, Vec<f64>)> = None;
            for s in &c.starts {
                if let Some(fit) = levenberg_marquardt(&f, s, &c.scale, &c.bounds, 2) {
                    if best.as_ref().map_or(true, |b| fit.sse < b.0) {
                        best = Some((fit.sse, fit.params));
                    }
                }
            }
            if let Some((s, p)) = best {
                let mut c = c;
                c.effect.params = p;
                screened.push((s, c));
            }
            progress(k + 1, total);
        }
        screened.sort_by(|x, y| x.0.total_cmp(&y.0));
        screened.truncate(opts.shortlist);
        let mut scored: Vec<Scored> = Vec::new();
        let done = total - opts.shortlist;
        for (k, (_, c)) in screened.into_iter().enumerate() {
            let f = |p: &[f64]| ctx.train_residual(&with(&base, &c.effect, p));
            progress(done + k + 1, total);
            let Some(fit) = levenberg_marquardt(&f, &c.effect.params, &c.scale, &c.bounds, 30)
            else {
                continue;
            };
            let mut c = c;
            c.effect.params = fit.params.clone();
            let Some(s1sim) = ctx.full(&with(&base, &c.effect, &fit.params)) else {
                continue;
            };
            let held = ctx.held_residual(&s1sim);
            let s1 = sse(&held);
            let ne = n_eff(&held);
            let p = fit.params.len() as f64;
            let dbic = ne * (s1 / s0).ln() + p * ne.ln();
            scored.push(Scored {
                cand: c,
                ci_half: fit.ci_half,
                held,
                dbic,
            });
        }
        let Some(best) = scored.into_iter().min_by(|x, y| x.dbic.total_cmp(&y.dbic)) else {
            break;
        };
        let s1 = sse(&best.held);
        if !(best.dbic < -opts.bic_threshold && s1 < 0.97 * s0) {
            break;
        }
        let params = best.cand.effect.params.clone();
        accepted.push((best.cand, best.ci_half));
        // Joint refit of everything accepted in this run.
        if accepted.len() > 1 {
            joint_refit(&ctx, &fixed, &mut accepted);
        }
        let new_sim = ctx
            .full(&current(&accepted))
            .ok_or_else(|| DiscoveryError::Model {
                model: model.id.clone(),
                what: "extended model failed to simulate".into(),
            })?;
        let change: Vec<Vec<f64>> = new_sim
            .meas
            .iter()
            .zip(&sim.meas)
            .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p - q).collect())
            .collect();
        let e = &accepted.last().expect("just pushed").0.effect;
        let _ = params;
        let ev = sentences(model, e, &summary, &change);
        let after = summarise(model, &data, &residual(&data, &new_sim.meas), &new_sim.meas);
        causes.push(Cause {
            id: e.id.clone(),
            component: e.component_label(),
            attribution: attribution(model, &data, e, &new_sim),
            parameters: BTreeMap::new(),
            evidence: ev,
            gain: Gain {
                heldout_rms_before: summary.heldout_rms,
                heldout_rms_after: after.heldout_rms,
            },
        });
        sim = new_sim;
        summary = after;
    }
    // Parameters after the final joint refit.
    for (cause, (c, ci)) in causes.iter_mut().zip(&accepted) {
        cause.parameters = parameters(model, &c.effect, ci);
    }
    let mut extended = model.clone();
    extended.effects = current(&accepted);
    Ok(Outcome {
        report: DiscoveryReport {
            model: model.id.clone(),
            discrepancy_detected: !causes.is_empty(),
            causes,
            residual_before: before,
            residual_after: summary,
        },
        extended,
    })
}

fn joint_refit(ctx: &Ctx, fixed: &[Effect], accepted: &mut [(Candidate, Vec<f64>)]) {
    let mut p0 = Vec::new();
    let (mut scale, mut bounds) = (Vec::new(), Vec::new());
    for (c, _) in accepted.iter() {
        p0.extend(&c.effect.params);
        scale.extend(&c.scale);
        bounds.extend(&c.bounds);
    }
    let build = |p: &[f64]| -> Vec<Effect> {
        let mut out: Vec<Effect> = fixed.to_vec();
        let mut k = 0;
        for (c, _) in accepted.iter() {
            let mut e = c.effect.clone();
            let n = e.params.len();
            e.params = p[k..k + n].to_vec();
            k += n;
            out.push(e);
        }
        out
    };
    let f = |p: &[f64]| ctx.train_residual(&build(p));
    if let Some(fit) = levenberg_marquardt(&f, &p0, &scale, &bounds, 15) {
        let mut k = 0;
        for (c, ci) in accepted.iter_mut() {
            let n = c.effect.params.len();
            c.effect.params = fit.params[k..k + n].to_vec();
            *ci = fit.ci_half[k..k + n].to_vec();
            k += n;
        }
    }
}

fn parameters(model: &ReplayModel, e: &Effect, ci: &[f64]) -> BTreeMap<String, Estimate> {
    let cmd_unit = model
        .actuator_index(&e.component)
        .map_or("", |i| model.actuators[i].cmd_unit.as_str());
    let sensor_unit = model
        .sensor_index(&e.component)
        .map_or("", |i| model.sensors[i].unit.as_str());
    let names = e.form.param_names(e.params.len(), cmd_unit, sensor_unit);
    let mut out: BTreeMap<String, Estimate> = names
        .into_iter()
        .zip(e.params.iter().zip(ci))
        .map(|(n, (&v, &h))| {
            (
                n,
                Estimate {
                    value: v,
                    ci95: [v - h, v + h],
                },
            )
        })
        .collect();
    // Derived totals (intervals combined as if independent: an approximation, said here).
    let total = |key: &str, out: &mut BTreeMap<String, Estimate>| {
        let v: f64 = e.params.iter().sum();
        let h = ci.iter().map(|h| h * h).sum::<f64>().sqrt();
        out.insert(
            key.into(),
            Estimate {
                value: v,
                ci95: [v - h, v + h],
            },
        );
    };
    match e.form {
        Form::KvCreep { .. } => total("creep_gain_total", &mut out),
        Form::PlayHysteresis { .. } => total("play_weight_total", &mut out),
        Form::CubicStiffness { x_ref_m } => {
            let k = 1.0 / (x_ref_m * x_ref_m);
            let (v, h) = (e.params[0] * k, ci[0] * k);
            out.insert(
                "cubic_per_m2".into(),
                Estimate {
                    value: v,
                    ci95: [v - h, v + h],
                },
            );
        }
        _ => {}
    }
    out
}

/// Where a displacement loss sits, from the auxiliary channels `aux:sgs_<a>` (actuator
/// elongation), `aux:preload_<a>` (preload block) and `aux:port_<a>` (input port).
fn attribution(model: &ReplayModel, data: &Prepared, e: &Effect, sim: &Sim) -> Option<String> {
    if e.id != "gain_loss" {
        return None;
    }
    let a = model.actuator_index(&e.component)?;
    let loss = e.params[0];
    let x = &sim.actuator[a];
    let slope = |key: &str| -> Option<f64> {
        let y = data.aux.get(&format!("{key}_{}", e.component))?;
        let (num, den) = x
            .iter()
            .zip(y)
            .fold((0.0, 0.0), |(n, d), (x, y)| (n + x * y, d + x * x));
        (den > 0.0).then(|| num / den)
    };
    let lost = |s: f64| 1.0 - s > 0.5 * loss;
    let text = match (slope("sgs"), slope("preload"), slope("port")) {
        (Some(s), _, _) if lost(s) => "the actuator itself (the SGS already sees the loss; not a DLM)".into(),
        (_, Some(p), _) if lost(p) => "dlm_preload".into(),
        (_, Some(_), Some(q)) => if lost(q) { "dlm_input_port".into() } else { "dlm_lever".into() },
        (_, None, Some(q)) => if lost(q) { "dlm_preload or dlm_input_port: the input port sees the loss, and no preload-block signal tells the two apart".into() } else { "dlm_lever".into() },
        (_, Some(_), None) => "dlm_input_port or dlm_lever: the preload block moves as modelled, and no input-port signal tells the two apart".into(),
        _ => "dlm_preload, dlm_input_port or dlm_lever: the recorded signals (no preload-block or input-port displacement) cannot tell them apart".into(),
    };
    Some(text)
}
