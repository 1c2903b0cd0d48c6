//! What the data support: a cause stays only if it earns its place on the held-out part on
//! top of all the others, and if its parameters are distinguishable from "no effect"; and
//! the 95 % intervals it is reported with are honest — from the fit's curvature where that
//! exists, from a profile of the training misfit where it does not (a staircase in an LSB, a
//! parameter the data barely touch), and marked when a value sits at a bound of the fit.

use nalgebra::DMatrix;

use super::effect::{chi2_95, Effect};
use super::fit::n_eff;
use super::fit_context::{sse, Ctx};
use super::model::ReplayModel;
use super::report::Estimate;

/// Why a cause is not supported, or `None` when it is. `effects` is the whole extended list
/// (the model's own first), `k` the cause's index in it, `cov` its covariance block and
/// `ci` its intervals.
pub(super) fn unsupported(
    ctx: &Ctx,
    effects: &[Effect],
    k: usize,
    cov: Option<&DMatrix<f64>>,
    ci: &[[f64; 2]],
) -> Option<(f64, String)> {
    let all = ctx.full(effects)?;
    let held_all = ctx.held_residual(&all);
    let mut rest = effects.to_vec();
    let e = rest.remove(k);
    let without = ctx.full(&rest)?;
    let (s_all, s_without) = (sse(&held_all), sse(&ctx.held_residual(&without)));
    let ne = n_eff(&held_all);
    // Held-out BIC of keeping it: the misfit it removes against the price of its parameters.
    let keep = ne * (s_without / s_all.max(1e-300)).ln() - e.params.len() as f64 * ne.ln();
    if !(keep > 0.0) {
        return Some((
            keep,
            format!(
                "its held-out gain on top of the others does not pay for its {} parameter(s) (ΔBIC {keep:.1})",
                e.params.len()
            ),
        ));
    }
    let nominal_zeta = ctx
        .model
        .actuator_index(&e.component)
        .map_or(0.0, |a| ctx.model.actuators[a].mode_zeta);
    let null = e.form.null_params(e.params.len(), nominal_zeta);
    if null.is_empty() {
        return None;
    }
    let d: Vec<f64> = null.iter().map(|&(i, v)| e.params[i] - v).collect();
    let wald = cov.and_then(|c| {
        let sub = DMatrix::from_fn(null.len(), null.len(), |r, q| c[(null[r].0, null[q].0)]);
        let inv = sub.try_inverse()?;
        let dv = nalgebra::DVector::from_column_slice(&d);
        Some((dv.transpose() * inv * &dv)[(0, 0)])
    });
    let excluded = match wald {
        Some(w) if w.is_finite() => w > chi2_95(null.len()),
        // No usable covariance: the (profile) intervals themselves must exclude the null.
        _ => null.iter().any(|&(i, v)| !(ci[i][0] <= v && v <= ci[i][1])),
    };
    (!excluded).then(|| {
        (
            keep,
            "its 95 % interval does not exclude \"no effect\"".to_string(),
        )
    })
}

/// The 95 % interval of parameter `j` of the effect at `k` in `effects`: `half` from the
/// fit's covariance when that is finite and non-zero, else a profile of the training misfit
/// (the others held at their values: a conditional profile, narrower than the full one,
/// which the note says). Bounds of the fit clip the interval and are named.
pub(super) fn interval(
    ctx: &Ctx,
    effects: &[Effect],
    k: usize,
    j: usize,
    half: f64,
    bounds: (f64, f64),
    scale: f64,
) -> Estimate {
    let v = effects[k].params[j];
    let (lo_b, hi_b) = bounds;
    let tol = 1e-6 * scale.abs().max(1e-300);
    let at = if (v - lo_b).abs() <= tol {
        Some(format!("at its lower bound {lo_b:.4e} of the fit"))
    } else if (v - hi_b).abs() <= tol {
        Some(format!("at its upper bound {hi_b:.4e} of the fit"))
    } else {
        None
    };
    let mut est = if half.is_finite() && half > 0.0 {
        Estimate::new(v, [(v - half).max(lo_b), (v + half).min(hi_b)])
    } else {
        let (lo, hi) = profile(ctx, effects, k, j, bounds, scale);
        Estimate {
            value: v,
            ci95: [lo, hi],
            note: Some("interval from a profile of the training misfit (the fit's curvature does not determine it)".into()),
        }
    };
    if let Some(a) = at {
        est.note = Some(match est.note {
            Some(n) => format!("{a}; {n}"),
            None => a,
        });
    }
    est
}

/// Where the training misfit, with parameter `j` moved from its value, rises by the 95 %
/// χ²(1) level of the fit's own (correlation-inflated) noise variance: outward steps that
/// double, then bisection. An end that reaches a bound of the fit is that bound; one the
/// misfit never leaves within it is ±∞ (the data do not bound the parameter).
fn profile(
    ctx: &Ctx,
    effects: &[Effect],
    k: usize,
    j: usize,
    bounds: (f64, f64),
    scale: f64,
) -> (f64, f64) {
    let at = |x: f64| -> Option<f64> {
        let mut e = effects.to_vec();
        e[k].params[j] = x;
        ctx.train_residual(&e).map(|r| sse(&r))
    };
    let Some(r0) = ctx.train_residual(effects) else {
        return (f64::NEG_INFINITY, f64::INFINITY);
    };
    let (n, p) = (r0.len() as f64, effects[k].params.len() as f64);
    let s0 = sse(&r0);
    let sigma2 = s0 / (n - p).max(1.0) * (n / n_eff(&r0));
    let limit = s0 + chi2_95(1) * sigma2;
    let v = effects[k].params[j];
    let h0 = (1e-3 * v.abs()).max(1e-3 * scale.abs()).max(1e-300);
    let end = |dir: f64, bound: f64| -> f64 {
        let mut inside = v;
        let mut h = h0;
        for _ in 0..40 {
            let x = v + dir * h;
            if (x - bound) * dir >= 0.0 {
                return match at(bound) {
                    Some(s) if s > limit => bisect(&at, inside, bound, limit),
                    _ if bound.is_finite() => bound,
                    _ => dir * f64::INFINITY,
                };
            }
            match at(x) {
                Some(s) if s <= limit => inside = x,
                _ => return bisect(&at, inside, x, limit),
            }
            h *= 2.0;
        }
        dir * f64::INFINITY
    };
    (end(-1.0, bounds.0), end(1.0, bounds.1))
}

fn bisect(at: &dyn Fn(f64) -> Option<f64>, mut inside: f64, mut outside: f64, limit: f64) -> f64 {
    for _ in 0..8 {
        let m = 0.5 * (inside + outside);
        match at(m) {
            Some(s) if s <= limit => inside = m,
            _ => outside = m,
        }
    }
    0.5 * (inside + outside)
}

/// The parameter names of `e` in `model`'s units (see [`super::effect::Form::param_names`]).
pub(super) fn names(model: &ReplayModel, e: &Effect) -> Vec<String> {
    let cmd_unit = model
        .actuator_index(&e.component)
        .map_or("", |i| model.actuators[i].cmd_unit.as_str());
    let sensor_unit = model
        .sensor_index(&e.component)
        .map_or("", |i| model.sensors[i].unit.as_str());
    e.form.param_names(e.params.len(), cmd_unit, sensor_unit)
}
