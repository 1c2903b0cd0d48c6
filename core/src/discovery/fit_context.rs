//! The fitting context of one discovery run ([`Ctx`]): the parts of the training record the
//! candidate fits and the screen replay, the base model's lines they reuse, and the
//! noise-normalised residuals on them and on the held-out part. Shared by the candidate
//! rounds ([`super::round`]), the forward and exchange steps ([`super::select`]) and the
//! closed-loop joint refit ([`super::closed_loop::stepwise`]).

use super::data::Prepared;
use super::effect::Effect;
use super::model::ReplayModel;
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
    pub(super) fn screen_residual(&self, effects: &[Effect]) -> Option<Vec<f64>> {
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
