//! Learning control on paper 000's circle: the closed-loop circle run is repeated, and after
//! each trial a feedforward table added to the task-space reference (x, y, θ) is corrected
//! from the fused-probe tracking error by `control::ilc`, the same law on each axis.
//!
//! The law is designed on a model — the controller's own PID and output low-pass around a
//! first-order SGS servo with unit static gain and the one-sample computation delay — and
//! run on the full plant (FE plate modes, lever losses, PPCA hysteresis and creep, probe
//! noise, thermal drift). Every trial is a fresh run of the whole experiment (approach,
//! dwell, revolution, dwell) with its own noise seed, so nothing but the table carries over.

use super::circle_run::{run_circle_with, CircleConfig, CircleResult};
use super::controller::TaskController;
use super::model::PlanarError;
use super::setup::PlanarSetup;
use super::static_calibration::StaticCalibration;
use crate::control::ilc::{IlcLaw, IlcSettings};
use crate::control::ilc_lifted::{frequency_bound, frequency_response, Convergence, Lifted};
use crate::metrics::circle::CircleMetrics;

/// Learning settings of a circle run.
#[derive(Debug, Clone, PartialEq)]
pub struct IlcCircleConfig {
    /// The circle experiment each trial runs.
    pub circle: CircleConfig,
    /// Learning gain γ [-].
    pub gain: f64,
    /// −3 dB frequency of the Q filter [Hz].
    pub q_cutoff_hz: f64,
    /// Learning updates [-]; trials = updates + 1 (trial 0 plays no table).
    pub iterations: usize,
    /// Lead [samples]; None = the lead that minimises the frequency-domain bound.
    pub lead: Option<usize>,
    /// Closed-loop bandwidth of the SGS servo in the design model [Hz].
    pub model_servo_hz: f64,
    /// Trials averaged (the last ones) for the repeatable-motion metrics [-].
    pub average_last: usize,
}

/// One trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// Paper metrics on the fused probe pose.
    pub measured: CircleMetrics,
    /// Paper metrics on the true pose (the simulator's; no probe noise).
    pub truth: CircleMetrics,
    /// RMS over the run and the x, y axes of the Q-filtered measured error [m]: the
    /// repeatable part the law learns from.
    pub filtered_error_rms_m: f64,
    /// RMS over the run and the x, y axes of the true error [m].
    pub truth_error_rms_m: f64,
}

/// Result of a learning run.
#[derive(Debug, Clone)]
pub struct IlcCircleResult {
    /// Trials in order; trial 0 is the plain closed loop.
    pub trials: Vec<Trial>,
    /// Metrics of the fused pose averaged sample by sample over the last `average_last`
    /// trials: probe noise falls as 1/√K, what is repeatable stays.
    pub averaged: CircleMetrics,
    /// Lifted-system figures of the law on the design model.
    pub convergence: Convergence,
    /// The law.
    pub law: IlcLaw,
    /// The learned table after the last update (x, y [m], θ [rad] per control period).
    pub table: Vec<[f64; 3]>,
    /// The last trial's run.
    pub last: CircleResult,
}

/// Longest design-model impulse response [s].
const IMPULSE_S: f64 = 3.0;
/// Trial length of the lifted-system check [samples] (dense: an n³ eigen-decomposition).
const CHECK_SAMPLES: usize = 600;
/// Largest lead searched [samples].
const MAX_LEAD: usize = 400;

/// Impulse response of the design model from the reference of axis x to its measured pose
/// (per unit, per control period), truncated where it has decayed to 10⁻⁷ of its peak.
pub fn design_impulse(cfg: &CircleConfig, servo_hz: f64) -> Result<Vec<f64>, PlanarError> {
    if !(servo_hz.is_finite() && servo_hz > 0.0) {
        return Err(PlanarError::Invalid(format!(
            "design-model servo bandwidth {servo_hz} Hz must be positive"
        )));
    }
    let dt = 1.0 / cfg.control_rate_hz;
    let mut ctrl = TaskController::new(cfg.pid, cfg.output_lowpass_hz, dt)?;
    let a = (-2.0 * std::f64::consts::PI * servo_hz * dt).exp();
    let n = (IMPULSE_S / dt).round() as usize;
    // A 1 nm impulse keeps the controller far inside its output limit (the response per unit
    // is then that of the linear loop).
    const PULSE: f64 = 1e-9;
    let (mut y, mut h) = (0.0, Vec::with_capacity(n));
    for k in 0..n {
        h.push(y / PULSE);
        let r = if k == 0 { PULSE } else { 0.0 };
        let c = ctrl.update([r, 0.0, 0.0], [y, 0.0, 0.0])[0];
        y = a * y + (1.0 - a) * c;
    }
    let peak = h.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let last = h.iter().rposition(|v| v.abs() > 1e-7 * peak).unwrap_or(0);
    h.truncate(last + 1);
    Ok(h)
}

/// The law for `cfg` on the design model `h`: the given lead or the one with the smallest
/// frequency-domain bound.
fn design_law(cfg: &IlcCircleConfig, h: &[f64]) -> Result<IlcLaw, PlanarError> {
    let settings = |lead| IlcSettings {
        gain: cfg.gain,
        lead,
        q_cutoff_hz: Some(cfg.q_cutoff_hz),
        dt: 1.0 / cfg.circle.control_rate_hz,
    };
    let err = |e: crate::control::ilc::IlcError| PlanarError::Invalid(e.to_string());
    let lead = match cfg.lead {
        Some(l) => l,
        None => {
            let response = frequency_response(h, 512);
            let mut best = (f64::INFINITY, 0);
            for l in 0..=MAX_LEAD {
                let b = frequency_bound(&response, &IlcLaw::new(&settings(l)).map_err(err)?);
                if b < best.0 {
                    best = (b, l);
                }
            }
            best.1
        }
    };
    IlcLaw::new(&settings(lead)).map_err(err)
}

/// Run `cfg.iterations` learning updates on fresh plants of `setup` (seeds `seed`, `seed` + 1,
/// …) with the workspace calibration `cal`. Refuses a law that is not a contraction on the
/// design model.
pub fn run_circle_ilc(
    setup: &PlanarSetup,
    cal: Option<StaticCalibration>,
    cfg: &IlcCircleConfig,
    seed: u64,
) -> Result<IlcCircleResult, PlanarError> {
    if cfg.average_last == 0 || cfg.average_last > cfg.iterations + 1 {
        return Err(PlanarError::Invalid(format!(
            "average over the last {} of {} trials",
            cfg.average_last,
            cfg.iterations + 1
        )));
    }
    let mut circle = cfg.circle.clone();
    circle.calibration = cal.or(circle.calibration);
    let h = design_impulse(&circle, cfg.model_servo_hz)?;
    let law = design_law(cfg, &h)?;
    let convergence = Lifted::new(&h, &law, CHECK_SAMPLES)
        .map_err(|e| PlanarError::Invalid(e.to_string()))?
        .convergence();
    match convergence.spectral_radius {
        Some(rho) if rho < 1.0 => {}
        other => {
            return Err(PlanarError::Invalid(format!(
                "learning law (gain {}, lead {}) does not converge on the design model: \
                 ρ(Q(I − LP)) = {other:?}",
                law.gain(),
                law.lead()
            )))
        }
    }
    let mut table: Vec<[f64; 3]> = Vec::new();
    let mut trials = Vec::with_capacity(cfg.iterations + 1);
    let mut sum: Vec<[f64; 3]> = Vec::new();
    let mut last = None;
    for j in 0..=cfg.iterations {
        let mut plant = setup.plant(seed.wrapping_add(j as u64))?;
        let run = run_circle_with(&mut plant, &setup.kin, &circle, &table)?;
        let n = run.samples.len();
        if table.is_empty() {
            table = vec![[0.0; 3]; n];
            sum = vec![[0.0; 3]; n];
        }
        let error = |axis: usize, truth: bool| -> Vec<f64> {
            run.samples
                .iter()
                .map(|s| {
                    s.reference[axis]
                        - if truth {
                            s.truth[axis]
                        } else {
                            s.measured[axis]
                        }
                })
                .collect()
        };
        let rms_xy = |a: &[f64], b: &[f64]| {
            (a.iter().chain(b).map(|v| v * v).sum::<f64>() / (2 * n) as f64).sqrt()
        };
        let (ex, ey) = (error(0, false), error(1, false));
        let truth_poses: Vec<[f64; 3]> = run.samples.iter().map(|s| s.truth).collect();
        trials.push(Trial {
            measured: run.metrics,
            truth: run.metrics_of(&truth_poses)?,
            filtered_error_rms_m: rms_xy(&law.apply_q(&ex), &law.apply_q(&ey)),
            truth_error_rms_m: rms_xy(&error(0, true), &error(1, true)),
        });
        if j + cfg.average_last > cfg.iterations {
            for (acc, s) in sum.iter_mut().zip(&run.samples) {
                (0..3).for_each(|i| acc[i] += s.measured[i]);
            }
        }
        if j < cfg.iterations {
            for axis in 0..3 {
                let u: Vec<f64> = table.iter().map(|t| t[axis]).collect();
                let e = if axis < 2 {
                    [&ex, &ey][axis].clone()
                } else {
                    error(2, false)
                };
                let next = law
                    .update(&u, &e)
                    .map_err(|e| PlanarError::Invalid(e.to_string()))?;
                table.iter_mut().zip(next).for_each(|(t, v)| t[axis] = v);
            }
        }
        last = Some(run);
    }
    let last = last.expect("at least one trial runs");
    let k = cfg.average_last as f64;
    let mean: Vec<[f64; 3]> = sum.iter().map(|s| s.map(|v| v / k)).collect();
    Ok(IlcCircleResult {
        trials,
        averaged: last.metrics_of(&mean)?,
        convergence,
        law,
        table,
        last,
    })
}
