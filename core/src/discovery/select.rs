//! The selection loop: score every candidate ([`super::round`]), accept the best if its
//! held-out BIC is significant and the residual is still above the noise floor, refit all
//! accepted jointly, try exchanging each earlier pick for a better one, repeat until nothing
//! significant remains.

use std::collections::BTreeMap;

use nalgebra::DMatrix;

use super::data::Prepared;
use super::effect::{Effect, Form};
use super::evidence::{residual, sentences, summarise};
use super::fit::{levenberg_marquardt, n_eff};
use super::fit_context::{sse, Ctx};
use super::library::Candidate;
use super::model::ReplayModel;
use super::report::{Cause, DiscoveryReport, Estimate, Gain, ResidualSummary};
use super::round::{rival_sentence, score_round};
use super::simulate::{simulate, Sim};
use super::staircase::estimate_noise;
use super::support::{interval, names, unsupported};

pub use super::fit_context::FIT_SAMPLES;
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
    /// A held-out RMS above this factor × the noise floor is a discrepancy even when no
    /// library effect explains it (the report then says so).
    pub unexplained_factor: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            train: (0.0, 0.6),
            max_causes: 4,
            shortlist: 6,
            noise_factor: 1.05,
            bic_threshold: 10.0,
            unexplained_factor: 1.1,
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

/// An accepted extension with its 95 % half-widths and the ranking that singled it out.
#[derive(Clone)]
struct Accepted {
    cand: Candidate,
    ci_half: Vec<f64>,
    cov: Option<DMatrix<f64>>,
    rivals: String,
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
    if let Some((s, _)) = nominal
        .meas
        .iter()
        .enumerate()
        .find(|(_, y)| y.iter().any(|v| !v.is_finite()))
    {
        return Err(DiscoveryError::Data(format!(
            "the nominal replay of meas:{} is not finite: the recorded commands are out of any range the model can take",
            model.sensors[s].name
        )));
    }
    data.check_magnitudes(model, &nominal.meas);
    estimate_noise(model, &mut data, &nominal);
    let mut accepted = select(model, &mut data, &fixed, &nominal, opts, progress)?;
    let ctx = Ctx::new(model, &data);
    let dropped = prune(&ctx, &fixed, &mut accepted);
    order_by_share(&ctx, &fixed, &mut accepted);
    let before = summarise(model, &data, &residual(&data, &nominal.meas), &nominal.meas);
    if !before.heldout_rms.is_finite() {
        return Err(DiscoveryError::Data(
            "the held-out residual of the nominal replay is not finite".into(),
        ));
    }
    let (causes, after) = report_causes(&ctx, &fixed, &accepted, &before, nominal)?;
    let mut extended = model.clone();
    extended.effects = current(&fixed, &accepted);
    Ok(Outcome {
        report: DiscoveryReport {
            model: model.id.clone(),
            // Wrong beyond the noise floor even if no library effect explains it.
            discrepancy_detected: !causes.is_empty()
                || before
                    .diagnostics
                    .get("heldout_rms_over_noise")
                    .is_some_and(|&z| z > opts.unexplained_factor),
            causes,
            residual_before: before,
            residual_after: after,
            noise: data.noise_floors(model),
            dropped,
            warnings: data.warnings.clone(),
        },
        extended,
    })
}

/// The error of an extended model that no longer simulates.
fn failed(model: &ReplayModel) -> DiscoveryError {
    DiscoveryError::Model {
        model: model.id.clone(),
        what: "extended model failed to simulate".into(),
    }
}

/// The forward selection on top of the model's own effects `fixed` (whose replay is
/// `nominal`): round by round the best significant candidate is accepted, the accepted ones
/// refitted jointly and exchanged, until the held-out residual is at the noise floor, nothing
/// significant remains or `opts.max_causes` are accepted.
fn select(
    model: &ReplayModel,
    data: &mut Prepared,
    fixed: &[Effect],
    nominal: &Sim,
    opts: &Options,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Accepted>, DiscoveryError> {
    let mut accepted: Vec<Accepted> = Vec::new();
    let mut sim = nominal.clone();
    for _round in 0..opts.max_causes {
        let ctx = &mut Ctx::new(model, data);
        let held0 = ctx.held_residual(&sim);
        let s0 = sse(&held0);
        if (s0 / held0.len() as f64).sqrt() < opts.noise_factor {
            break;
        }
        let base = current(fixed, &accepted);
        ctx.rebase(&base);
        let scored = score_round(ctx, &base, &sim, opts.shortlist, progress);
        let rivals = rival_sentence(&scored);
        // The best-ranked candidate that is significant on its own held-out residual.
        let Some(best) = scored
            .into_iter()
            .find(|c| c.dbic < -opts.bic_threshold && sse(&c.held) < 0.97 * s0)
        else {
            break;
        };
        let kept = accepted.clone();
        accepted.push(Accepted {
            cand: best.cand,
            ci_half: best.ci_half,
            cov: best.cov,
            rivals,
        });
        if accepted.len() > 1 {
            joint_refit(ctx, fixed, &mut accepted);
            exchange(ctx, fixed, &mut accepted, opts, progress);
        }
        let new_sim = ctx
            .full(&current(fixed, &accepted))
            .ok_or_else(|| failed(ctx.model))?;
        // The joint refit is on the training part: if the whole set no longer improves the
        // held-out part by the acceptance margin, undo this round and stop.
        if sse(&ctx.held_residual(&new_sim)) >= 0.97 * s0 {
            accepted = kept;
            break;
        }
        sim = new_sim;
        // With the cause in the model the floor may turn out lower than the nominal residual
        // said: the next round's stop test is judged against that ([`Prepared::refine_noise`]).
        let last = &accepted[accepted.len() - 1].cand.effect;
        let after = format!("`{}` at {}", last.id, last.component_label());
        data.refine_noise(model, &residual(data, &sim.meas), &after);
    }
    Ok(accepted)
}

/// The causes largest share first, each with the gain it brings on top of the ones before it
/// (final parameters), from the nominal replay `nominal` whose residual `before` summarises;
/// and the summary after the last.
fn report_causes(
    ctx: &Ctx,
    fixed: &[Effect],
    accepted: &[Accepted],
    before: &ResidualSummary,
    nominal: Sim,
) -> Result<(Vec<Cause>, ResidualSummary), DiscoveryError> {
    let (model, data) = (ctx.model, ctx.data);
    let mut summary = before.clone();
    let mut prev = nominal;
    let mut causes = Vec::new();
    for k in 0..accepted.len() {
        let next = ctx
            .full(&current(fixed, &accepted[..=k]))
            .ok_or_else(|| failed(model))?;
        let change: Vec<Vec<f64>> = next
            .meas
            .iter()
            .zip(&prev.meas)
            .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p - q).collect())
            .collect();
        let acc = &accepted[k];
        let e = &acc.cand.effect;
        let mut evidence = sentences(model, e, &summary, &change);
        evidence.push(acc.rivals.clone());
        let after = summarise(model, data, &residual(data, &next.meas), &next.meas);
        causes.push(Cause {
            id: e.id.clone(),
            component: e.component_label(),
            attribution: attribution(model, data, e, &next),
            parameters: parameters(ctx, &current(fixed, &accepted[..=k]), fixed.len() + k, acc),
            evidence,
            gain: Gain {
                heldout_rms_before: summary.heldout_rms,
                heldout_rms_after: after.heldout_rms,
            },
        });
        prev = next;
        summary = after;
    }
    Ok((causes, summary))
}

/// The model's own effects followed by the accepted ones.
fn current(fixed: &[Effect], acc: &[Accepted]) -> Vec<Effect> {
    fixed
        .iter()
        .cloned()
        .chain(acc.iter().map(|a| a.cand.effect.clone()))
        .collect()
}

fn same(a: &Effect, b: &Effect) -> bool {
    a.id == b.id && a.component_label() == b.component_label()
}

/// Exchange step: with two or more causes accepted, an early greedy pick may have absorbed
/// part of a later effect (a creep standing in for a gain loss on a neighbouring line). For
/// each accepted cause in turn, score the candidates in its place on top of the others; swap
/// for the best-ranked one if it is not the incumbent and the held-out BIC of the whole set
/// improves by the threshold (one pass per acceptance: a second pass never changed the fixed-
/// seed suites and doubled the cost).
fn exchange(
    ctx: &mut Ctx,
    fixed: &[Effect],
    accepted: &mut [Accepted],
    opts: &Options,
    progress: &mut dyn FnMut(usize, usize),
) {
    for i in 0..accepted.len() {
        let Some(sim_cur) = ctx.full(&current(fixed, accepted)) else {
            return;
        };
        let s_cur = sse(&ctx.held_residual(&sim_cur));
        let mut rest = current(fixed, accepted);
        rest.remove(fixed.len() + i);
        let Some(sim_rest) = ctx.full(&rest) else {
            continue;
        };
        ctx.rebase(&rest);
        let scored = score_round(ctx, &rest, &sim_rest, opts.shortlist, progress);
        let rivals = rival_sentence(&scored);
        let Some(best) = scored.into_iter().next() else {
            continue;
        };
        if same(&best.cand.effect, &accepted[i].cand.effect) {
            continue;
        }
        let ne = n_eff(&best.held);
        let dp = best.cand.effect.params.len() as f64 - accepted[i].cand.effect.params.len() as f64;
        let dbic = ne * (sse(&best.held) / s_cur).ln() + dp * ne.ln();
        if dbic < -opts.bic_threshold {
            accepted[i] = Accepted {
                cand: best.cand,
                ci_half: best.ci_half,
                cov: best.cov,
                rivals,
            };
            joint_refit(ctx, fixed, accepted);
        }
    }
}

fn joint_refit(ctx: &Ctx, fixed: &[Effect], accepted: &mut [Accepted]) {
    let mut p0 = Vec::new();
    let (mut scale, mut bounds) = (Vec::new(), Vec::new());
    for a in accepted.iter() {
        p0.extend(&a.cand.effect.params);
        scale.extend(&a.cand.scale);
        bounds.extend(&a.cand.bounds);
    }
    let build = |p: &[f64]| -> Vec<Effect> {
        let mut out: Vec<Effect> = fixed.to_vec();
        let mut k = 0;
        for a in accepted.iter() {
            let mut e = a.cand.effect.clone();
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
        for a in accepted.iter_mut() {
            let n = a.cand.effect.params.len();
            a.cand.effect.params = fit.params[k..k + n].to_vec();
            a.ci_half = fit.ci_half[k..k + n].to_vec();
            a.cov = fit
                .cov
                .as_ref()
                .map(|c| c.view((k, k), (n, n)).into_owned());
            k += n;
        }
    }
}

/// Drop the causes the data do not support ([`unsupported`]), the weakest first, refitting the
/// others each time; returns what was dropped and why.
fn prune(ctx: &Ctx, fixed: &[Effect], accepted: &mut Vec<Accepted>) -> Vec<String> {
    let mut notes = Vec::new();
    loop {
        let effects = current(fixed, accepted);
        let mut worst: Option<(usize, f64, String)> = None;
        for (i, acc) in accepted.iter().enumerate() {
            let k = fixed.len() + i;
            let ci: Vec<[f64; 2]> = parameter_intervals(ctx, &effects, k, acc)
                .into_iter()
                .map(|e| e.ci95)
                .collect();
            if let Some((keep, why)) = unsupported(ctx, &effects, k, acc.cov.as_ref(), &ci) {
                if worst.as_ref().map_or(true, |w| keep < w.1) {
                    worst = Some((i, keep, why));
                }
            }
        }
        let Some((i, _, why)) = worst else {
            break;
        };
        let e = &accepted[i].cand.effect;
        notes.push(format!(
            "`{}` at {} was dropped: {why}",
            e.id,
            e.component_label()
        ));
        accepted.remove(i);
        if !accepted.is_empty() {
            joint_refit(ctx, fixed, accepted);
        }
    }
    notes
}

/// Order the causes by how much of the held-out residual each one explains with the others
/// in place (the growth of the held-out SSE when it alone is taken out, final parameters), the
/// largest first: the greedy acceptance order is the search's, and on a record whose loop the
/// fitted hysteresis form matches only in part a sensor drift can rank first in round one
/// while the hysteresis, once accepted, carries most of the discrepancy.
fn order_by_share(ctx: &Ctx, fixed: &[Effect], accepted: &mut [Accepted]) {
    if accepted.len() < 2 {
        return;
    }
    let all = current(fixed, accepted);
    let Some(base) = ctx.full(&all).map(|s| sse(&ctx.held_residual(&s))) else {
        return;
    };
    let share: Vec<f64> = (0..accepted.len())
        .map(|i| {
            let mut rest = all.clone();
            rest.remove(fixed.len() + i);
            ctx.full(&rest)
                .map_or(f64::INFINITY, |s| sse(&ctx.held_residual(&s)) - base)
        })
        .collect();
    let mut order: Vec<usize> = (0..accepted.len()).collect();
    order.sort_by(|&a, &b| share[b].total_cmp(&share[a]));
    let sorted: Vec<Accepted> = order.iter().map(|&i| accepted[i].clone()).collect();
    accepted.clone_from_slice(&sorted);
}

/// The honest interval of every parameter of the cause at `k` in `effects` ([`interval`]).
fn parameter_intervals(ctx: &Ctx, effects: &[Effect], k: usize, acc: &Accepted) -> Vec<Estimate> {
    (0..effects[k].params.len())
        .map(|j| {
            interval(
                ctx,
                effects,
                k,
                j,
                acc.ci_half.get(j).copied().unwrap_or(f64::INFINITY),
                acc.cand.bounds[j],
                acc.cand.scale[j],
            )
        })
        .collect()
}

fn parameters(
    ctx: &Ctx,
    effects: &[Effect],
    k: usize,
    acc: &Accepted,
) -> BTreeMap<String, Estimate> {
    let e = &effects[k];
    let ci = &acc.ci_half;
    let mut out: BTreeMap<String, Estimate> = names(ctx.model, e)
        .into_iter()
        .zip(parameter_intervals(ctx, effects, k, acc))
        .collect();
    // Derived totals (intervals combined as if independent: an approximation, said here).
    let total = |key: &str, out: &mut BTreeMap<String, Estimate>| {
        let v: f64 = e.params.iter().sum();
        let h = ci.iter().map(|h| h * h).sum::<f64>().sqrt();
        out.insert(key.into(), Estimate::new(v, [v - h, v + h]));
    };
    match e.form {
        Form::KvCreep { .. } => total("creep_gain_total", &mut out),
        Form::PlayHysteresis { .. } => total("play_weight_total", &mut out),
        Form::CubicStiffness { x_ref_m } => {
            let k = 1.0 / (x_ref_m * x_ref_m);
            let (v, h) = (e.params[0] * k, ci[0] * k);
            out.insert("cubic_per_m2".into(), Estimate::new(v, [v - h, v + h]));
        }
        _ => {}
    }
    if let Some((k, v, h)) = super::closed_loop::effects::derived(ctx.model, e, ci) {
        out.insert(k, Estimate::new(v, [v - h, v + h]));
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
