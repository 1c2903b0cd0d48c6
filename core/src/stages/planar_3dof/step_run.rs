//! Closed-loop step response of the planar stage, in-process: what servo filters buy. The
//! loop is `circle_run`'s (fused probes → PID → output low-pass → DLM compensator → PPCA
//! servos, one-sample computation delay) with the PID gains scaled by a factor and, if set,
//! servo filters; the stage approaches the working pose, dwells, then steps in x.
//!
//! The gain margin is measured, not modelled: the largest gain factor at which the loop still
//! settles (inside `settle_band` — 2 % of the step plus 4 σ of the probe noise at rest — for
//! the last `TAIL_S`, no stroke clipping, no probe out of range), found by bisection on the
//! simulated plant with its 280 Hz plate modes.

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

/// Step-response figures, judged against a settle band [m].
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// Peak overshoot of x over the step, as a fraction of the step [-].
    pub overshoot: f64,
    /// 10→90 % rise time [s].
    pub rise_s: f64,
    /// Time after the step from which x stays within the band of the step [s] (None: it
    /// leaves the band during the last `TAIL_S`, or never enters it).
    pub settling_s: Option<f64>,
    /// Peak-to-peak of x over the last `TAIL_S`, as a fraction of the step [-].
    pub residual: f64,
    /// Whether a PPCA command was clipped at its stroke after the approach.
    pub clipped: bool,
    /// Whether a probe left its measuring range (the run stops there).
    pub diverged: bool,
    /// The settle band used [m].
    pub band_m: f64,
}

impl StepResponse {
    /// Settled: inside the band for at least the last `TAIL_S`, no clipping, no divergence.
    pub fn settles(&self) -> bool {
        self.settling_s.is_some() && !self.clipped && !self.diverged
    }
}

/// Time at the end of the record over which the loop must stay in its band [s].
pub const TAIL_S: f64 = 0.1;

/// The settle band [m] of a step of `step_m` [m] on a loop whose dwell noise (standard
/// deviation of the measured x at rest) is `noise_m` [m]: 2 % of the step plus 4 σ of the
/// noise. A fixed fraction of the step alone is stricter than the probes allow: at a 5 µm
/// step 2 % is 100 nm, while the fused x at rest has σ ≈ 30 nm, so a settled loop still
/// leaves a 100 nm band now and then; 4 σ is left by noise once in ≈ 16 000 samples.
pub fn settle_band(step_m: f64, noise_m: f64) -> f64 {
    0.02 * step_m.abs() + 4.0 * noise_m
}

/// One recorded step: x relative to the working pose after the step, and what the dwell and
/// the run showed.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRun {
    /// (time after the step [s], measured x − working x [m]).
    pub xs: Vec<(f64, f64)>,
    /// Step [m].
    pub step_m: f64,
    /// Standard deviation of the measured x over the last 0.2 s of the dwell [m].
    pub dwell_noise_m: f64,
    /// Whether a PPCA command was clipped at its stroke after the approach.
    pub clipped: bool,
    /// Whether a probe left its measuring range (the run stopped there).
    pub diverged: bool,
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
) -> Result<StepRun, PlanarError> {
    let dt = 1.0 / cfg.control_rate_hz;
    let comp = DlmCompensator::new(kin.clone(), cfg.stroke, cfg.calibration.as_ref())?;
    let mid = comp.working_pose();
    let mut ctrl = TaskController::new(gains, cfg.output_lowpass_hz, dt)?;
    let filters = ServoFilters::new(servo, 3, cfg.control_rate_hz)?;
    ctrl.set_filters(filters.is_active().then_some(filters))?;
    let layout: ProbeLayout = *plant.layout();
    plant.zero_probes_at(mid);
    let zero_off = plant.probe_zero();
    let t_step = APPROACH_S + DWELL_S;
    let steps = ((t_step + AFTER_S) / dt).round() as usize;
    let (mut clipped, mut diverged) = (false, false);
    let mut xs = Vec::with_capacity(steps);
    let mut dwell = Vec::new();
    for k in 0..steps {
        let t = k as f64 * dt;
        let s = plant.sample_probes_flagged(dt);
        if s.iter().any(|v| !v.is_finite()) {
            // A probe out of range: the loop has run away.
            diverged = true;
            break;
        }
        let y = layout.fuse_exact(std::array::from_fn(|i| s[i] + zero_off[i]));
        let c = 0.5 - 0.5 * (std::f64::consts::PI * (t / APPROACH_S).min(1.0)).cos();
        let mut r = mid.map(|m| m * c);
        if t >= t_step - 0.2 && t < t_step {
            dwell.push(y[0] - mid[0]);
        }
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
    let n = dwell.len().max(1) as f64;
    let mean = dwell.iter().sum::<f64>() / n;
    let var = dwell.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    Ok(StepRun {
        xs,
        step_m,
        dwell_noise_m: var.sqrt(),
        clipped,
        diverged,
    })
}

impl StepRun {
    /// The figures of this run against the settle band `band_m` [m].
    pub fn figures(&self, band_m: f64) -> StepResponse {
        let step = self.step_m;
        let frac: Vec<(f64, f64)> = self.xs.iter().map(|(t, x)| (*t, x / step)).collect();
        let first = |lvl: f64| frac.iter().find(|(_, v)| *v >= lvl).map(|(t, _)| *t);
        let rise_s = match (first(0.1), first(0.9)) {
            (Some(a), Some(b)) => b - a,
            _ => f64::INFINITY,
        };
        let overshoot = frac.iter().map(|(_, v)| v - 1.0).fold(0.0, f64::max);
        let tol = band_m / step.abs();
        let last_out = frac.iter().rposition(|(_, v)| (v - 1.0).abs() > tol);
        let complete = !self.diverged && !frac.is_empty();
        let settling_s = match last_out {
            _ if !complete => None,
            None => Some(0.0),
            Some(i) if i + 1 < frac.len() => Some(frac[i + 1].0),
            _ => None,
        }
        .filter(|t| *t <= AFTER_S - TAIL_S);
        let tail_from = frac.last().map_or(0.0, |l| l.0 - TAIL_S);
        let (lo, hi) = frac
            .iter()
            .filter(|(t, _)| *t >= tail_from)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, v)| {
                (a.min(*v), b.max(*v))
            });
        StepResponse {
            overshoot,
            rise_s,
            settling_s,
            residual: hi - lo,
            clipped: self.clipped,
            diverged: self.diverged,
            band_m,
        }
    }
}

/// The measured gain limit of one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainLimit {
    /// Largest gain factor at which the loop settles [-] (0: not even at 1).
    pub scale: f64,
    /// Settle band used, from the dwell noise of the run at factor 1 [m].
    pub band_m: f64,
}

/// Largest gain factor in [1, `max_scale`] at which the loop settles (bisection to 2 %), on
/// fresh plants from `new_plant`. The band is `settle_band` of the run at factor 1: the
/// noise of the nominal loop, not of each run (a loop near its limit rings at rest and would
/// widen its own band).
pub fn gain_limit(
    new_plant: &dyn Fn() -> Result<PlanarPlant, PlanarError>,
    kin: &Kinematics,
    cfg: &CircleConfig,
    servo: &ServoFilterParams,
    step_m: f64,
    max_scale: f64,
) -> Result<GainLimit, PlanarError> {
    let run = |s: f64| {
        run_step(
            &mut new_plant()?,
            kin,
            cfg,
            scaled(cfg.pid, s),
            servo,
            step_m,
        )
    };
    let nominal = run(1.0)?;
    let band_m = settle_band(step_m, nominal.dwell_noise_m);
    let limit = |scale| GainLimit { scale, band_m };
    let settles = |s: f64| -> Result<bool, PlanarError> { Ok(run(s)?.figures(band_m).settles()) };
    if !nominal.figures(band_m).settles() {
        return Ok(limit(0.0));
    }
    if settles(max_scale)? {
        return Ok(limit(max_scale));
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
    Ok(limit(lo))
}
