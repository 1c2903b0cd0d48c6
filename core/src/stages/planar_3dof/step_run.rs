//! Closed-loop step response of the planar stage, in-process: what servo filters buy. The
//! loop is `circle_run`'s (fused probes → PID → output low-pass → DLM compensator → PPCA
//! servos, one-sample computation delay) with the PID gains scaled by a factor and, if set,
//! servo filters; the stage approaches the working pose, dwells, then steps in x.
//!
//! The gain margin is measured, not modelled: the largest gain factor at which the loop still
//! settles (residual oscillation below 1 % of the step, no stroke clipping), found by
//! bisection on the simulated plant with its 280 Hz plate modes.

use super::circle_run::CircleConfig;
use super::compensator::DlmCompensator;
use super::controller::TaskController;
use super::fusion::ProbeLayout;
use super::kinematics::Kinematics;
use super::model::PlanarError;
use super::plant::PlanarPlant;
use crate::control::pid::PidGains;
use crate::control::servo_filter::{ServoFilterParams, ServoFilters};

/// Cosine approach to the working pose [s].
const APPROACH_S: f64 = 0.4;
/// Dwell before the step [s].
const DWELL_S: f64 = 0.3;
/// Time recorded after the step [s].
const AFTER_S: f64 = 0.5;

/// Step-response figures.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// Peak overshoot of x over the step, as a fraction of the step [-].
    pub overshoot: f64,
    /// 10→90 % rise time [s].
    pub rise_s: f64,
    /// Time after the step from which x stays within 2 % of the step [s] (None: never).
    pub settling_s: Option<f64>,
    /// Peak-to-peak of x over the last 0.1 s, as a fraction of the step [-].
    pub residual: f64,
    /// Whether a PPCA command was clipped at its stroke after the approach.
    pub clipped: bool,
}

impl StepResponse {
    /// Settled: residual oscillation below 1 % of the step and no clipping.
    pub fn settles(&self) -> bool {
        self.residual < 0.01 && !self.clipped && self.settling_s.is_some()
    }
}

/// `base`'s gains × `scale`.
pub fn scaled(base: PidGains, scale: f64) -> PidGains {
    PidGains {
        kp: base.kp * scale,
        ki: base.ki * scale,
        kd: base.kd * scale,
        derivative_filter_s: base.derivative_filter_s,
    }
}

/// Step of `step_m` [m] in x on `plant` under `cfg`'s loop with PID gains `gains` and servo
/// filters `servo`.
pub fn run_step(
    plant: &mut PlanarPlant,
    kin: &Kinematics,
    cfg: &CircleConfig,
    gains: PidGains,
    servo: &ServoFilterParams,
    step_m: f64,
) -> Result<StepResponse, PlanarError> {
    let dt = 1.0 / cfg.control_rate_hz;
    let comp = DlmCompensator::new(kin.clone(), cfg.stroke, cfg.calibration.as_ref())?;
    let mid = comp.working_pose();
    let mut ctrl = TaskController::new(gains, cfg.output_lowpass_hz, dt)?;
    let filters = ServoFilters::new(servo, 3, cfg.control_rate_hz).map_err(PlanarError::Invalid)?;
    ctrl.set_filters(filters.is_active().then_some(filters))?;
    let layout: ProbeLayout = *plant.layout();
    plant.zero_probes_at(mid);
    let zero_off = plant.probe_zero();
    let t_step = APPROACH_S + DWELL_S;
    let steps = ((t_step + AFTER_S) / dt).round() as usize;
    let mut clipped = false;
    let mut xs = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * dt;
        let s = plant.sample_probes(dt)?;
        let y = layout.fuse_exact(std::array::from_fn(|i| s[i] + zero_off[i]));
        let c = 0.5 - 0.5 * (std::f64::consts::PI * (t / APPROACH_S).min(1.0)).cos();
        let mut r = mid.map(|m| m * c);
        if t >= t_step {
            r[0] += step_m;
            xs.push((t - t_step, y[0] - mid[0]));
        }
        let next = comp.linear(ctrl.update(r, y))?;
        clipped |= next.clamped && t >= APPROACH_S;
        let cmd = next.ppca;
        for _ in 0..cfg.substeps {
            plant.step(cmd);
        }
    }
    Ok(figures(&xs, step_m, clipped))
}

fn figures(xs: &[(f64, f64)], step: f64, clipped: bool) -> StepResponse {
    let frac: Vec<(f64, f64)> = xs.iter().map(|(t, x)| (*t, x / step)).collect();
    let first = |lvl: f64| frac.iter().find(|(_, v)| *v >= lvl).map(|(t, _)| *t);
    let rise_s = match (first(0.1), first(0.9)) {
        (Some(a), Some(b)) => b - a,
        _ => f64::INFINITY,
    };
    let overshoot = frac.iter().map(|(_, v)| v - 1.0).fold(0.0, f64::max);
    let last_out = frac.iter().rposition(|(_, v)| (v - 1.0).abs() > 0.02);
    let settling_s = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < frac.len() => Some(frac[i + 1].0),
        _ => None,
    };
    let tail_from = frac.last().map_or(0.0, |l| l.0 - 0.1);
    let tail = frac
        .iter()
        .filter(|(t, _)| *t >= tail_from)
        .map(|(_, v)| *v);
    let (lo, hi) = tail.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    StepResponse {
        overshoot,
        rise_s,
        settling_s,
        residual: hi - lo,
        clipped,
    }
}

/// Largest gain factor in [1, `max_scale`] at which the loop settles (bisection to 2 %), on
/// fresh plants from `new_plant`; 0 if it does not settle at 1.
pub fn gain_limit(
    new_plant: &dyn Fn() -> Result<PlanarPlant, PlanarError>,
    kin: &Kinematics,
    cfg: &CircleConfig,
    servo: &ServoFilterParams,
    step_m: f64,
    max_scale: f64,
) -> Result<f64, PlanarError> {
    let settles = |s: f64| -> Result<bool, PlanarError> {
        Ok(run_step(
            &mut new_plant()?,
            kin,
            cfg,
            scaled(cfg.pid, s),
            servo,
            step_m,
        )?
        .settles())
    };
    if !settles(1.0)? {
        return Ok(0.0);
    }
    if settles(max_scale)? {
        return Ok(max_scale);
    }
    let (mut lo, mut hi) = (1.0, max_scale);
    while hi / lo > 1.02 {
        let mid = (lo * hi).sqrt();
        if settles(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
