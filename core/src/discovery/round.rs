//! One candidate round of the selection: every library candidate on top of a base model, a
//! short screen from each starting point (two Levenberg–Marquardt iterations), a full fit of
//! the shortlist on the training part, and each scored on the held-out part by a BIC on the
//! effective sample size (correlated residuals). Also the fitting context shared by the
//! forward and exchange steps of [`super::select`].

use super::data::Prepared;
use super::diagnostics::rms;
use super::effect::Effect;
use super::evidence::residual;
use super::fit::{levenberg_marquardt, n_eff};
use super::library::{candidates, Candidate, DataStats};
use super::model::ReplayModel;
use super::simulate::{simulate, Signals, Sim};

/// At most this many training samples enter the candidate fits.
pub const FIT_SAMPLES: usize = 100_000;

pub(super) struct Ctx<'a> {
    pub(super) model: &'a ReplayModel,
    pub(super) data: &'a Prepared,
    /// Signals cut at the end of the training part (training fits never need later samples).
    sig_train: Signals,
    /// Training sample indices (subsampled to bound the fit's row count).
    train_idx: Vec<usize>,
}

impl<'a> Ctx<'a> {
    pub(super) fn new(model: &'a ReplayModel, data: &'a Prepared) -> Self {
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

    pub(super) fn train_residual(&self, effects: &[Effect]) -> Option<Vec<f64>> {
        let sim = simulate(self.model, effects, &self.sig_train)?;
        let mut r = Vec::with_capacity(self.train_idx.len() * sim.meas.len());
        for (s, y) in sim.meas.iter().enumerate() {
            let (m, sg) = (&self.data.meas[s], self.data.sigma[s]);
            r.extend(self.train_idx.iter().map(|&i| (m[i] - y[i]) / sg));
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    pub(super) fn full(&self, effects: &[Effect]) -> Option<Sim> {
        simulate(self.model, effects, &self.data.sig)
    }

    /// Noise-normalised held-out residual.
    pub(super) fn held_residual(&self, sim: &Sim) -> Vec<f64> {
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

pub(super) fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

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
    let (a, b) = data.train;
    let s0 = sse(&ctx.held_residual(sim));
    let res = residual(data, &sim.meas);
    let stats = DataStats {
        dt_s: data.sig.dt_s,
        duration_s: data.sig.time[b - 1] - data.sig.time[a],
        cmd: data.sig.cmd.iter().map(|c| &c[a..b]).collect(),
        actuator: sim.actuator.iter().map(|c| &c[a..b]).collect(),
        residual: res.iter().map(|c| &c[a..b]).collect(),
        meas_rms: data.meas.iter().map(|m| rms(&m[a..b])).collect(),
    };
    let cands = candidates(ctx.model, &stats, base);
    let total = cands.len() + shortlist;
    let mut screened: Vec<(f64, Candidate)> = Vec::new();
    for (k, c) in cands.into_iter().enumerate() {
        let f = |p: &[f64]| ctx.train_residual(&with(base, &c.effect, p));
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
        if let Some((s, p)) = best {
            let mut c = c;
            c.effect.params = p;
            screened.push((s, c));
        }
        progress(k + 1, total);
    }
    screened.sort_by(|x, y| x.0.total_cmp(&y.0));
    screened.truncate(shortlist);
    let mut scored: Vec<Scored> = Vec::new();
    let done = total - shortlist;
    for (k, (_, c)) in screened.into_iter().enumerate() {
        let f = |p: &[f64]| ctx.train_residual(&with(base, &c.effect, p));
        progress(done + k + 1, total);
        let Some(fit) = levenberg_marquardt(&f, &c.effect.params, &c.scale, &c.bounds, 30) else {
            continue;
        };
        // A closed-loop axis scores each candidate with the accepted terms refit with it.
        let (set, fit) = super::closed_loop::stepwise::joint(ctx, base, &c, &fit.params)
            .unwrap_or_else(|| (with(base, &c.effect, &fit.params), fit));
        let mut c = c;
        c.effect.params = fit.params.clone();
        let Some(s1sim) = ctx.full(&set) else {
            continue;
        };
        let held = ctx.held_residual(&s1sim);
        let ne = n_eff(&held);
        let p = fit.params.len() as f64;
        let ratio = sse(&held) / s0;
        let dbic = ne * ratio.ln() + p * ne.ln();
        scored.push(Scored {
            cand: c,
            ci_half: fit.ci_half,
            cov: fit.cov,
            held,
            dbic,
            ne,
            ratio,
        });
    }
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
