//! One candidate round of the selection: every library candidate on top of a base model, a
//! short screen from each starting point (two Levenberg–Marquardt iterations), a full fit of
//! the shortlist on the training part, and each scored on the held-out part by a BIC on the
//! effective sample size (correlated residuals), in the fitting context of
//! [`super::fit_context`].

use super::effect::Effect;
use super::evidence::residual;
use super::fit::{levenberg_marquardt, n_eff};
use super::fit_context::{sse, Ctx};
use super::library::{candidates, Candidate, DataStats};
use super::parallel::map_ordered;
use super::simulate::Sim;

pub(super) fn with(base: &[Effect], e: &Effect, p: &[f64]) -> Vec<Effect> {
    let mut v = base.to_vec();
    let mut e = e.clone();
    e.params = p.to_vec();
    v.push(e);
    v
}

pub(super) struct Scored {
    pub(super) cand: Candidate,
    pub(super) ci_half: Vec<f64>,
    pub(super) cov: Option<nalgebra::DMatrix<f64>>,
    pub(super) held: Vec<f64>,
    pub(super) dbic: f64,
    /// Effective sample size of `held` and its SSE ratio to the base's.
    ne: f64,
    ratio: f64,
}

/// Score every candidate on top of `base` (whose full simulation is `sim`): screened,
/// shortlisted, fully fitted, ranked by held-out ΔBIC against `base` (best first).
/// `progress(done, total)` is called as candidates finish.
pub(super) fn score_round(
    ctx: &Ctx,
    base: &[Effect],
    sim: &Sim,
    shortlist: usize,
    progress: &mut dyn FnMut(usize, usize),
) -> Vec<Scored> {
    let data = ctx.data;
    let s0 = sse(&ctx.held_residual(sim));
    let res = residual(data, &sim.meas);
    let stats = DataStats::of_training(data, sim, &res);
    let cands = candidates(ctx.model, &stats, base);
    let total = cands.len() + shortlist;
    let n_cands = cands.len();
    let screen = |c: Candidate| -> Option<(f64, Candidate)> {
        let f = |p: &[f64]| ctx.screen_residual(&with(base, &c.effect, p));
        let mut best: Option<(f64, Vec<f64>)> = None;
        // Many starts (a grid): one simulation each, LM from the best two only.
        let starts: Vec<&Vec<f64>> = if c.starts.len() > 3 {
            let mut at: Vec<(f64, &Vec<f64>)> = c
                .starts
                .iter()
                .filter_map(|s| f(s).map(|r| (sse(&r), s)))
                .collect();
            at.sort_by(|x, y| x.0.total_cmp(&y.0));
            at.into_iter().take(2).map(|(_, s)| s).collect()
        } else {
            c.starts.iter().collect()
        };
        for s in starts {
            if let Some(fit) = levenberg_marquardt(&f, s, &c.scale, &c.bounds, 2) {
                if best.as_ref().map_or(true, |b| fit.sse < b.0) {
                    best = Some((fit.sse, fit.params));
                }
            }
        }
        let (s, p) = best?;
        let mut c = c;
        c.effect.params = p;
        Some((s, c))
    };
    let mut screened: Vec<(f64, Candidate)> =
        map_ordered(cands, screen, &mut |d| progress(d, total))
            .into_iter()
            .flatten()
            .collect();
    screened.sort_by(|x, y| x.0.total_cmp(&y.0));
    screened.truncate(shortlist);
    let fit_one = |(_, c): (f64, Candidate)| -> Option<Scored> {
        let f = |p: &[f64]| ctx.train_residual(&with(base, &c.effect, p));
        let fit = levenberg_marquardt(&f, &c.effect.params, &c.scale, &c.bounds, 30)?;
        // A closed-loop axis scores each candidate with the accepted terms refit with it.
        let (set, fit) = super::closed_loop::stepwise::joint(ctx, base, &c, &fit.params)
            .unwrap_or_else(|| (with(base, &c.effect, &fit.params), fit));
        let mut c = c;
        c.effect.params = fit.params.clone();
        let s1sim = ctx.full(&set)?;
        let held = ctx.held_residual(&s1sim);
        let ne = n_eff(&held);
        let p = fit.params.len() as f64;
        let ratio = sse(&held) / s0;
        let dbic = ne * ratio.ln() + p * ne.ln();
        Some(Scored {
            cand: c,
            ci_half: fit.ci_half,
            cov: fit.cov,
            held,
            dbic,
            ne,
            ratio,
        })
    };
    let mut scored: Vec<Scored> =
        map_ordered(screened, fit_one, &mut |d| progress(n_cands + d, total))
            .into_iter()
            .flatten()
            .collect();
    // Rank on one sample size for all (the median n_eff): each candidate's own n_eff rewards
    // a whiter leftover, not a better fit; the acceptance test keeps the candidate's own.
    let mut nes: Vec<f64> = scored.iter().map(|s| s.ne).collect();
    nes.sort_by(|a, b| a.total_cmp(b));
    let nc = nes.get(nes.len() / 2).copied().unwrap_or(2.0);
    let key = |s: &Scored| nc * s.ratio.ln() + s.cand.effect.params.len() as f64 * nc.ln();
    scored.sort_by(|x, y| key(x).total_cmp(&key(y)));
    scored
}

/// The ranking that singled the winner out: its held-out ΔBIC and the runners-up's.
pub(super) fn rival_sentence(scored: &[Scored]) -> String {
    let name = |s: &Scored| {
        format!(
            "`{}` at {}",
            s.cand.effect.id,
            s.cand.effect.component_label()
        )
    };
    let mut out = match scored.first() {
        Some(b) => format!("held-out ΔBIC {:.1} for {}", b.dbic, name(b)),
        None => return String::new(),
    };
    let rest: Vec<String> = scored[1..]
        .iter()
        .take(3)
        .map(|s| format!("{} {:.1}", name(s), s.dbic))
        .collect();
    if !rest.is_empty() {
        out.push_str(&format!("; next: {}", rest.join(", ")));
    }
    out
}
