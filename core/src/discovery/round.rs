//! One candidate round of the selection: every library candidate on top of a base model, a
//! short screen from each starting point (two Levenberg–Marquardt iterations), a full fit of
//! the shortlist on the training part, and each scored on the held-out part by a BIC on the
//! effective sample size (correlated residuals). Also the fitting context shared by the
//! forward and exchange steps of [`super::select`].

use super::data::Prepared;
use super::effect::Effect;
use super::evidence::residual;
use super::fit::{levenberg_marquardt, n_eff};
use super::library::{candidates, Candidate, DataStats};
use super::model::ReplayModel;
use super::parallel::map_ordered;
use super::simulate::{Compiled, Lines, Signals, Sim};

/// At most this many training samples enter the candidate fits.
pub const FIT_SAMPLES: usize = 100_000;

/// At most this many training samples enter the screen (two LM iterations from each start
/// of every candidate, only to rank them for the shortlist): a long record's candidates are
/// ranked on its first part, the shortlist is then fitted on [`FIT_SAMPLES`].
pub const SCREEN_SAMPLES: usize = 20_000;

/// A contiguous head of the training part the fits replay, with the sample indices (a
/// stride, to bound the fit's row count) whose residuals they use.
struct Part {
    /// Signals cut at the end of the part (training fits never need later samples).
    sig: Signals,
    /// Training sample indices (subsampled to bound the fit's row count).
    idx: Vec<usize>,
    /// The base model's lines over `sig`, which a candidate's replay reuses ([`Ctx::rebase`]).
    lines: Lines,
}

impl Part {
    /// The first `limit` samples of the training part (contiguous, so the stateful effects
    /// replay correctly).
    fn new(model: &ReplayModel, data: &Prepared, limit: usize) -> Self {
        let (a, b) = data.train;
        let b = b.min(a + limit);
        let stride = ((b - a) * model.sensors.len() / 60_000).max(1);
        Part {
            sig: Signals {
                time: data.sig.time[..b].to_vec(),
                dt_s: data.sig.dt_s,
                cmd: data.sig.cmd.iter().map(|c| c[..b].to_vec()).collect(),
            },
            idx: (a..b).step_by(stride).collect(),
            lines: Lines::default(),
        }
    }
}

pub(super) struct Ctx<'a> {
    pub(super) model: &'a ReplayModel,
    pub(super) data: &'a Prepared,
    train: Part,
    screen: Part,
    /// The base model's lines over the whole record.
    full_lines: Lines,
}

impl<'a> Ctx<'a> {
    pub(super) fn new(model: &'a ReplayModel, data: &'a Prepared) -> Self {
        // Long records: the fits use the first FIT_SAMPLES of the training part; held-out
        // scoring uses all of it.
        Ctx {
            model,
            data,
            train: Part::new(model, data, FIT_SAMPLES),
            screen: Part::new(model, data, SCREEN_SAMPLES),
            full_lines: Lines::default(),
        }
    }

    /// Replay the lines of the model `base` once per part, for every later replay to reuse
    /// where its effects on a line are the same. Only speed depends on it: a line is reused
    /// only when its effects equal those it was replayed with.
    pub(super) fn rebase(&mut self, base: &[Effect]) {
        let lines = |sig: &Signals| {
            Compiled::new(self.model, base)
                .and_then(|c| c.lines(base, sig))
                .unwrap_or_default()
        };
        self.train.lines = lines(&self.train.sig);
        self.screen.lines = lines(&self.screen.sig);
        self.full_lines = lines(&self.data.sig);
    }

    /// Noise-normalised residual of `effects` on the fits' part of the training data.
    pub(super) fn train_residual(&self, effects: &[Effect]) -> Option<Vec<f64>> {
        self.part_residual(&self.train, effects)
    }

    /// The same on the screen's (shorter) part.
    fn screen_residual(&self, effects: &[Effect]) -> Option<Vec<f64>> {
        self.part_residual(&self.screen, effects)
    }

    fn part_residual(&self, part: &Part, effects: &[Effect]) -> Option<Vec<f64>> {
        let sim = Compiled::new(self.model, effects)?.run_reusing(
            effects,
            &part.sig,
            Some(&part.lines),
        )?;
        let mut r = Vec::with_capacity(part.idx.len() * sim.meas.len());
        for (s, y) in sim.meas.iter().enumerate() {
            let (m, sg) = (&self.data.meas[s], self.data.sigma[s]);
            r.extend(part.idx.iter().map(|&i| (m[i] - y[i]) / sg));
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    pub(super) fn full(&self, effects: &[Effect]) -> Option<Sim> {
        Compiled::new(self.model, effects)?.run_reusing(
            effects,
            &self.data.sig,
            Some(&self.full_lines),
        )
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
