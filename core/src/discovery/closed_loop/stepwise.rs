//! Stepwise scoring for a closed-loop axis: each shortlisted candidate is fitted together with
//! the axis terms accepted before it, not on top of their frozen values. The terms of a rigid
//! axis overlap (Coulomb friction fitted alone on EMPS takes 36 N, absorbing part of the
//! viscous force; a viscous term on top of that frozen value gains 23 % of the held-out SSE,
//! ΔBIC −0.3, where fitted jointly it is accepted at ΔBIC −31), and its replay is cheap (one
//! state, a few terms), so the refit costs little.
//! After an acceptance the selection refits the whole set jointly anyway
//! ([`crate::discovery::select`]); this makes the score of a candidate the one it will have.

use crate::discovery::effect::Effect;
use crate::discovery::fit::{levenberg_marquardt, Fit};
use crate::discovery::fit_context::Ctx;
use crate::discovery::library::Candidate;

/// The candidate `cand` with parameters `start`, fitted jointly with the accepted terms of
/// `base` (those after the model's own effects): (the effect set, the fit of the candidate's
/// parameters with their intervals from the joint covariance). `None` for an open-loop model
/// or when nothing was accepted yet.
pub(in crate::discovery) fn joint(
    ctx: &Ctx,
    base: &[Effect],
    cand: &Candidate,
    start: &[f64],
) -> Option<(Vec<Effect>, Fit)> {
    ctx.model.closed_loop.as_ref()?;
    let n_own = ctx.model.effects.len().min(base.len());
    let accepted = &base[n_own..];
    if accepted.is_empty() {
        return None;
    }
    let mut p0: Vec<f64> = accepted.iter().flat_map(|e| e.params.clone()).collect();
    // The accepted terms' scales from their values (their candidates' scales are not kept);
    // wide bounds: the replay refuses a non-positive mass itself.
    let mut scale: Vec<f64> = p0.iter().map(|v| 0.1 * v.abs().max(1e-6)).collect();
    let mut bounds = vec![(-1e12, 1e12); p0.len()];
    let n_acc = p0.len();
    p0.extend(start);
    scale.extend(&cand.scale);
    bounds.extend(&cand.bounds);
    let build = |p: &[f64]| -> Vec<Effect> {
        let mut out = base[..n_own].to_vec();
        let mut k = 0;
        for e in accepted.iter().chain(std::iter::once(&cand.effect)) {
            let mut e = e.clone();
            let n = e.params.len();
            e.params = p[k..k + n].to_vec();
            k += n;
            out.push(e);
        }
        out
    };
    let f = |p: &[f64]| ctx.train_residual(&build(p));
    let fit = levenberg_marquardt(&f, &p0, &scale, &bounds, 30)?;
    let set = build(&fit.params);
    Some((
        set,
        Fit {
            params: fit.params[n_acc..].to_vec(),
            sse: fit.sse,
            ci_half: fit.ci_half[n_acc..].to_vec(),
            cov: fit.cov.as_ref().map(|c| {
                let m = c.nrows() - n_acc;
                c.view((n_acc, n_acc), (m, m)).into_owned()
            }),
        },
    ))
}
