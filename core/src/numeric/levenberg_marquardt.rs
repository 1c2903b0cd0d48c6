//! Levenberg–Marquardt minimisation of ‖r(p)‖² for small dense problems: the one home of the
//! damped Gauss–Newton step that the discovery fits, the summary-data fits and the hexapod
//! valve/transfer-matrix fits share.
//!
//! The step solves (JᵀJ + λ·D) δ = −Jᵀr in scaled coordinates x = p/scale (J = ∂r/∂x), with
//! D the diagonal of JᵀJ floored so a flat direction is still damped. A step that lowers the
//! sum of squares is taken and λ shrinks; a rejected or singular one grows λ. The fit stops
//! when an iteration finds no step whose relative gain beats the tolerance.
//!
//! The callers' fits differ in their damping floor, λ factors, number of tries, tolerance and
//! Jacobian; those differences are the fields of [`Options`] rather than three copies of the
//! loop, so each caller keeps the numbers it had.

use nalgebra::{DMatrix, DVector};

/// λ at the start of every fit.
const LAMBDA_START: f64 = 1e-3;
/// λ grows by this factor when the damped normal equations are singular.
const LAMBDA_SINGULAR: f64 = 10.0;

/// A residual function: parameters → residuals, `None` where the model cannot be evaluated.
pub type Residuals<'a> = dyn Fn(&[f64]) -> Option<Vec<f64>> + 'a;

/// How the diagonal of JᵀJ is floored before λ multiplies it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DampingFloor {
    /// λ·(d + ε): ε added to every diagonal entry.
    Added(f64),
    /// λ·max(d, ε): ε only where the entry is smaller.
    AtLeast(f64),
}

/// The finite-difference step of parameter k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// h = c·scale_k (in the parameter's own units).
    Scaled(f64),
    /// h = factor·max(|p_k|, floor): relative to the parameter's current size.
    Relative {
        /// Relative step.
        factor: f64,
        /// Smallest |p_k| the step is taken relative to.
        floor: f64,
    },
}

/// The finite-difference Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Difference {
    /// (r(p + h·e_k) − r(p))/h; the step turns back where p + h would leave the upper bound.
    Forward(Step),
    /// (r(p + h·e_k) − r(p − h·e_k))/(2h); bounds are not consulted.
    Central(Step),
}

/// What a Jacobian evaluation that the model cannot evaluate does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OnFailedEvaluation {
    /// That column is zero (the parameter does not move this iteration).
    ZeroColumn,
    /// The fit fails ([`LmError::Jacobian`]).
    Abort,
}

/// Which Jacobian the result carries (for the caller's covariance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FinalJacobian {
    /// Evaluated afresh at the returned parameters; `None` if that evaluation fails.
    AtOptimum,
    /// The one at the last point reached by a step that beat the tolerance (or the start): a
    /// last step below the tolerance is taken but does not refresh it.
    LastSignificant,
}

/// The tuning of one kind of fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Most outer iterations (Jacobian evaluations in the loop).
    pub max_iterations: usize,
    /// Most trial steps per iteration before the fit stops.
    pub max_tries: usize,
    /// Floor of the damped diagonal.
    pub damping_floor: DampingFloor,
    /// λ is divided by this after a taken step.
    pub lambda_down: f64,
    /// λ never falls below this.
    pub lambda_min: f64,
    /// λ is multiplied by this after a rejected step.
    pub lambda_up: f64,
    /// A taken step whose relative gain (S − S′)/S is not above this ends the fit.
    pub tolerance: f64,
    /// How the Jacobian is formed.
    pub difference: Difference,
    /// What an evaluation failure inside the Jacobian does.
    pub on_failed_evaluation: OnFailedEvaluation,
    /// Which Jacobian the result carries.
    pub final_jacobian: FinalJacobian,
}

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LmError {
    /// The residuals cannot be evaluated at the start.
    #[error("the residuals cannot be evaluated at the starting point")]
    Start,
    /// A Jacobian evaluation failed under [`OnFailedEvaluation::Abort`].
    #[error("the residuals cannot be evaluated for the Jacobian at iteration {iteration}")]
    Jacobian {
        /// Iteration (from 1) whose Jacobian failed.
        iteration: usize,
    },
}

/// The minimum found.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Parameters.
    pub params: Vec<f64>,
    /// Residuals at `params`.
    pub residuals: Vec<f64>,
    /// Sum of squared residuals at `params`.
    pub sse: f64,
    /// Outer iterations used.
    pub iterations: usize,
    /// Jacobian in scaled coordinates (∂r/∂x, x = p/scale), as [`Options::final_jacobian`]
    /// says; `None` where it could not be evaluated.
    pub jacobian: Option<DMatrix<f64>>,
}

impl Minimum {
    /// (JᵀJ)⁻¹ in scaled coordinates; `None` where there is no Jacobian or JᵀJ is singular.
    pub fn inverse_jtj(&self) -> Option<DMatrix<f64>> {
        let j = self.jacobian.as_ref()?;
        (j.transpose() * j).try_inverse()
    }
}

fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

struct Problem<'f, 'a> {
    f: &'f Residuals<'a>,
    scale: &'f [f64],
    bounds: Option<&'f [(f64, f64)]>,
    options: &'f Options,
}

impl Problem<'_, '_> {
    fn clamp(&self, p: &mut [f64]) {
        if let Some(bounds) = self.bounds {
            for (v, &(lo, hi)) in p.iter_mut().zip(bounds) {
                *v = v.clamp(lo, hi);
            }
        }
    }

    fn step(&self, p: &[f64], k: usize) -> f64 {
        match self.options.difference {
            Difference::Forward(s) | Difference::Central(s) => match s {
                Step::Scaled(c) => c * self.scale[k],
                Step::Relative { factor, floor } => factor * p[k].abs().max(floor),
            },
        }
    }

    /// ∂r/∂x at p (r = f(p)); `None` if an evaluation fails under `Abort`.
    fn jacobian(&self, p: &[f64], r: &[f64]) -> Option<DMatrix<f64>> {
        let mut jac = DMatrix::zeros(r.len(), p.len());
        for k in 0..p.len() {
            let mut h = self.step(p, k);
            // (r⁺, r⁻, their distance in p) of this column's difference.
            let pair = match self.options.difference {
                Difference::Forward(_) => {
                    let mut q = p.to_vec();
                    if self.bounds.is_some_and(|b| q[k] + h > b[k].1) {
                        h = -h;
                    }
                    q[k] += h;
                    (self.f)(&q).map(|rq| (rq, None, h))
                }
                Difference::Central(_) => {
                    let (mut qp, mut qm) = (p.to_vec(), p.to_vec());
                    qp[k] += h;
                    qm[k] -= h;
                    (self.f)(&qp)
                        .zip((self.f)(&qm))
                        .map(|(a, b)| (a, Some(b), 2.0 * h))
                }
            };
            match pair {
                Some((plus, minus, dh)) => {
                    let minus = minus.as_deref().unwrap_or(r);
                    for (i, (a, b)) in plus.iter().zip(minus).enumerate().take(r.len()) {
                        jac[(i, k)] = (a - b) / dh * self.scale[k];
                    }
                }
                None => match self.options.on_failed_evaluation {
                    OnFailedEvaluation::ZeroColumn => {}
                    OnFailedEvaluation::Abort => return None,
                },
            }
        }
        Some(jac)
    }
}

/// Minimise ‖f(p)‖² from `start`. `scale` is each parameter's typical size (steps are taken in
/// p/scale); `bounds`, where given, clamp every trial point and the start.
pub fn minimise(
    f: &Residuals,
    start: &[f64],
    scale: &[f64],
    bounds: Option<&[(f64, f64)]>,
    options: &Options,
) -> Result<Minimum, LmError> {
    let pb = Problem {
        f,
        scale,
        bounds,
        options,
    };
    let np = start.len();
    let mut p = start.to_vec();
    pb.clamp(&mut p);
    let mut r = f(&p).ok_or(LmError::Start)?;
    let mut s = sse(&r);
    let mut lambda = LAMBDA_START;
    let mut iterations = 0;
    // The Jacobian of the last point reached by a significant step (or the start); `stale`
    // once a significant step has moved on from it.
    let mut jac: Option<DMatrix<f64>> = None;
    let mut stale = true;
    for it in 0..options.max_iterations {
        iterations = it + 1;
        if stale {
            jac = Some(
                pb.jacobian(&p, &r)
                    .ok_or(LmError::Jacobian { iteration: it + 1 })?,
            );
            stale = false;
        }
        let j = jac.as_ref().expect("evaluated above");
        let jtj = j.transpose() * j;
        let g = j.transpose() * DVector::from_column_slice(&r);
        let mut improved = false;
        for _ in 0..options.max_tries {
            let mut a = jtj.clone();
            for d in 0..np {
                a[(d, d)] += lambda
                    * match options.damping_floor {
                        DampingFloor::Added(e) => jtj[(d, d)] + e,
                        DampingFloor::AtLeast(e) => jtj[(d, d)].max(e),
                    };
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= LAMBDA_SINGULAR;
                continue;
            };
            let mut q: Vec<f64> = p
                .iter()
                .zip(step.iter())
                .zip(scale)
                .map(|((v, d), sc)| v + d * sc)
                .collect();
            pb.clamp(&mut q);
            if let Some(rq) = f(&q) {
                let sq = sse(&rq);
                if sq.is_finite() && sq < s {
                    let gain = (s - sq) / s.max(1e-300);
                    (p, r, s) = (q, rq, sq);
                    lambda = (lambda / options.lambda_down).max(options.lambda_min);
                    improved = gain > options.tolerance;
                    stale = improved;
                    break;
                }
            }
            lambda *= options.lambda_up;
        }
        if !improved {
            break;
        }
    }
    let jacobian = match options.final_jacobian {
        FinalJacobian::LastSignificant if !stale => jac,
        _ => pb.jacobian(&p, &r),
    };
    Ok(Minimum {
        params: p,
        residuals: r,
        sse: s,
        iterations,
        jacobian,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPTIONS: Options = Options {
        max_iterations: 100,
        max_tries: 20,
        damping_floor: DampingFloor::AtLeast(1e-9),
        lambda_down: 3.0,
        lambda_min: 1e-9,
        lambda_up: 4.0,
        tolerance: 1e-12,
        difference: Difference::Central(Step::Scaled(1e-4)),
        on_failed_evaluation: OnFailedEvaluation::Abort,
        final_jacobian: FinalJacobian::AtOptimum,
    };

    /// y = 2(1 − e^(−t/1.5)) sampled without noise, as residuals of (amplitude, τ).
    fn rise(p: &[f64]) -> Option<Vec<f64>> {
        (p[1] > 0.0).then(|| {
            (0..100)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    2.0 * (1.0 - (-t / 1.5).exp()) - p[0] * (1.0 - (-t / p[1]).exp())
                })
                .collect()
        })
    }

    #[test]
    fn every_difference_reaches_the_exact_minimum() {
        let forward = Options {
            difference: Difference::Forward(Step::Relative {
                factor: 1e-7,
                floor: 1e-3,
            }),
            ..OPTIONS
        };
        for o in [OPTIONS, forward] {
            let m = minimise(&rise, &[1.0, 0.5], &[1.0, 1.0], None, &o).unwrap();
            assert!((m.params[0] - 2.0).abs() < 1e-6, "{o:?}: {:?}", m.params);
            assert!((m.params[1] - 1.5).abs() < 1e-6, "{o:?}: {:?}", m.params);
            assert!(m.sse < 1e-12 && m.inverse_jtj().is_some());
        }
    }

    #[test]
    fn bounds_hold_and_a_failed_start_is_an_error() {
        let bounds = [(0.0, 1.8), (0.01, 10.0)];
        let o = Options {
            difference: Difference::Forward(Step::Scaled(1e-4)),
            on_failed_evaluation: OnFailedEvaluation::ZeroColumn,
            final_jacobian: FinalJacobian::LastSignificant,
            ..OPTIONS
        };
        let m = minimise(&rise, &[1.0, 0.5], &[1.0, 1.0], Some(&bounds), &o).unwrap();
        // The amplitude wants 2 but may not pass 1.8.
        assert_eq!(m.params[0], 1.8);
        assert!(m.sse > 0.0 && m.jacobian.is_some());
        assert_eq!(
            minimise(&rise, &[1.0, -1.0], &[1.0, 1.0], None, &o),
            Err(LmError::Start)
        );
    }
}
