//! Paper 000's circle-tracking experiment (Tables 7–8), in-process and deterministic:
//! 50 µm-diameter circle at 1, 2, 4, 8 µm/s, control at 1.24 kHz, physics at 10× that.
//!
//! Sequence: cosine approach from rest to the circle's start point, dwell, one revolution,
//! dwell. The circle is centred on the pose with all PPCAs at half stroke (the workspace
//! centre) at that pose's rotation. Metrics use the fused probe pose, as the paper's sensors
//! do; homing compares the mean pose over the two dwells (docs/papers.md §1(e)).
//!
//! Controllers:
//! - **semi-closed loop**: SGS servos only; set-points from the DLM-compensated inverse
//!   kinematics of the reference;
//! - **closed loop**: PID on the fused pose (k_p 1.2 [m/m], k_i 100 [1/s], k_d 0.005 [s],
//!   task-space error in m and rad), its output the task-space command mapped through the
//!   compensated kinematics, on top of the SGS inner loops. With these gains the derivative
//!   and proportional action would drive the 280 Hz plate modes (Q ≈ 25) unstable through the
//!   1.24 kHz loop delay; the derivative is filtered (30 Hz) and the PID output passes a
//!   second-order 40 Hz Butterworth low-pass — a design addition the paper does not describe.

use super::compensator::DlmCompensator;
use super::controller::TaskController;
use super::fusion::ProbeLayout;
use super::kinematics::Kinematics;
use super::model::{PlanarError, CHAINS};
use super::plant::PlanarPlant;
use super::static_calibration::StaticCalibration;
use crate::control::pid::PidGains;
use crate::metrics::circle::{circle_metrics, first_dlm_variation, CircleMetrics};
use crate::trajectory::circle::CircleTrajectory;

/// Which loop runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopMode {
    /// SGS servos + DLM-compensated kinematics.
    SemiClosed,
    /// PID on the capacitive probes + SGS inner loops.
    Closed,
}

/// Experiment settings.
#[derive(Debug, Clone, PartialEq)]
pub struct CircleConfig {
    /// Loop.
    pub mode: LoopMode,
    /// Tangential speed [m/s].
    pub speed: f64,
    /// Circle diameter [m].
    pub diameter: f64,
    /// Control rate [Hz].
    pub control_rate_hz: f64,
    /// Physics steps per control period [-].
    pub substeps: usize,
    /// Approach duration [s].
    pub approach_s: f64,
    /// Dwell before and after the revolution [s]; the homing windows are the last
    /// `homing_window_s` of each.
    pub dwell_s: f64,
    /// Averaging window of the homing metric [s].
    pub homing_window_s: f64,
    /// PID gains (closed loop).
    pub pid: PidGains,
    /// Cut-off of the low-pass after the PID [Hz].
    pub output_lowpass_hz: f64,
    /// PPCA stroke [m] (commands are clamped to [0, stroke]).
    pub stroke: f64,
    /// Workspace-test calibration of the stage (see `static_calibration`); None = trust the
    /// DLM-compensated kinematic model as it is.
    pub calibration: Option<StaticCalibration>,
}

impl CircleConfig {
    /// Paper 000's settings at `speed` [m/s] for `mode`.
    pub fn paper(mode: LoopMode, speed: f64) -> Self {
        CircleConfig {
            mode,
            speed,
            diameter: 50e-6,
            control_rate_hz: 1240.0,
            substeps: 10,
            approach_s: 1.0,
            dwell_s: 6.0,
            homing_window_s: 5.0,
            pid: PidGains {
                kp: 1.2,
                ki: 100.0,
                kd: 0.005,
                derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * 30.0),
            },
            output_lowpass_hz: 40.0,
            stroke: 45e-6,
            calibration: None,
        }
    }
}

/// One control-period record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Reference pose (x, y [m], θ [rad]).
    pub reference: [f64; 3],
    /// Fused measured pose.
    pub measured: [f64; 3],
    /// True pose.
    pub truth: [f64; 3],
    /// PPCA commands [m].
    pub command: [f64; 3],
    /// Preload displacement variation per chain [m].
    pub delta_pr: [f64; 3],
}

/// Result of one run.
#[derive(Debug, Clone)]
pub struct CircleResult {
    /// Paper metrics on the fused pose.
    pub metrics: CircleMetrics,
    /// 1st-DLM variation: max over chains of max − min δ_pr during the revolution [m].
    pub first_dlm_variation: f64,
    /// Circle centre [m] and radius [m] used by the metrics.
    pub centre: [f64; 2],
    /// Radius [m].
    pub radius: f64,
    /// Whether any PPCA command hit its stroke limits.
    pub saturated: bool,
    /// Records: approach, dwell, revolution, dwell.
    pub samples: Vec<Sample>,
    /// Index range of the revolution in `samples`.
    pub revolution: std::ops::Range<usize>,
    /// Homing averaging window [samples].
    pub window: usize,
}

impl CircleResult {
    /// The paper metrics of `poses` (one per sample of this run, e.g. the true pose or an
    /// average over repeated runs) over the same windows as `metrics`.
    pub fn metrics_of(&self, poses: &[[f64; 3]]) -> Result<CircleMetrics, PlanarError> {
        if poses.len() != self.samples.len() {
            return Err(PlanarError::Invalid(format!(
                "circle metrics of {} poses for a run of {} samples",
                poses.len(),
                self.samples.len()
            )));
        }
        revolution_metrics(
            poses,
            &self.revolution,
            self.window,
            self.centre,
            self.radius,
        )
    }
}

/// Metrics over the last `w` samples before `rev`, `rev` itself and `w` samples after it.
fn revolution_metrics(
    poses: &[[f64; 3]],
    rev: &std::ops::Range<usize>,
    w: usize,
    centre: [f64; 2],
    radius: f64,
) -> Result<CircleMetrics, PlanarError> {
    let lo = rev.start.checked_sub(w).ok_or_else(|| {
        PlanarError::Invalid(format!(
            "homing window {w} longer than the lead-in {}",
            rev.start
        ))
    })?;
    let sel: Vec<[f64; 2]> = poses[lo..(rev.end + w).min(poses.len())]
        .iter()
        .map(|p| [p[0], p[1]])
        .collect();
    circle_metrics(&sel, centre, radius, w).map_err(|e| PlanarError::Invalid(e.to_string()))
}

/// Run the circle experiment on `plant` with the controller's kinematic model `kin`.
pub fn run_circle(
    plant: &mut PlanarPlant,
    kin: &Kinematics,
    cfg: &CircleConfig,
) -> Result<CircleResult, PlanarError> {
    run_circle_with(plant, kin, cfg, &[])
}

/// `run_circle` with a feedforward table added to the reference: `feedforward[k]` (x, y [m],
/// θ [rad]) at control period k of the run, empty for none (learning control plays its table
/// this way).
pub fn run_circle_with(
    plant: &mut PlanarPlant,
    kin: &Kinematics,
    cfg: &CircleConfig,
    feedforward: &[[f64; 3]],
) -> Result<CircleResult, PlanarError> {
    if !(cfg.speed.is_finite() && cfg.speed > 0.0) {
        return Err(PlanarError::Invalid(format!(
            "circle speed {} m/s must be positive",
            cfg.speed
        )));
    }
    let dt = 1.0 / cfg.control_rate_hz;
    let comp = DlmCompensator::new(kin.clone(), cfg.stroke, cfg.calibration.as_ref())?;
    let mid = comp.working_pose();
    let mut ctrl = TaskController::new(cfg.pid, cfg.output_lowpass_hz, dt)?;
    let centre = [mid[0], mid[1]];
    let radius = cfg.diameter / 2.0;
    let circle = CircleTrajectory::new(centre, radius, cfg.speed, 0.0)
        .map_err(|e| PlanarError::Invalid(e.to_string()))?;
    let start = [centre[0] + radius, centre[1], mid[2]];
    let t_circle = cfg.approach_s + cfg.dwell_s;
    let t_end_circle = t_circle + circle.period_s();
    let t_total = t_end_circle + cfg.dwell_s;
    let reference = |t: f64| -> [f64; 3] {
        if t < cfg.approach_s {
            let s = 0.5 - 0.5 * (std::f64::consts::PI * t / cfg.approach_s).cos();
            [start[0] * s, start[1] * s, start[2] * s]
        } else if t < t_circle {
            start
        } else {
            let p = circle.position(t - t_circle);
            [p[0], p[1], mid[2]]
        }
    };
    let layout: ProbeLayout = *plant.layout();
    plant.zero_probes_at(mid);
    let zero_off = plant.probe_zero();
    let steps = (t_total / dt).round() as usize;
    if !feedforward.is_empty() && feedforward.len() != steps {
        return Err(PlanarError::Invalid(format!(
            "feedforward table of {} samples for a run of {steps}",
            feedforward.len()
        )));
    }
    let mut samples = Vec::with_capacity(steps);
    let mut cmd = [0.0; CHAINS];
    let mut saturated = false;
    for k in 0..steps {
        let t = k as f64 * dt;
        let s = plant.sample_probes(dt)?;
        let measured = layout.fuse_exact(std::array::from_fn(|i| s[i] + zero_off[i]));
        let mut r = reference(t);
        if let Some(f) = feedforward.get(k) {
            r = std::array::from_fn(|i| r[i] + f[i]);
        }
        let next = match cfg.mode {
            LoopMode::SemiClosed => comp.exact(r)?,
            LoopMode::Closed => comp.linear(ctrl.update(r, measured))?,
        };
        samples.push(Sample {
            t,
            reference: reference(t),
            measured,
            truth: plant.pose(),
            command: cmd,
            delta_pr: plant.delta_pr(),
        });
        // The DS1104 writes the new command at the next tick (one-sample computation delay).
        // The compensator keeps commands in the PPCA's range; clipping after the approach is
        // reported.
        saturated |= next.clamped && t >= cfg.approach_s;
        cmd = next.ppca;
        for _ in 0..cfg.substeps {
            plant.step(cmd);
        }
    }
    let i0 = (t_circle / dt).round() as usize;
    let i1 = ((t_end_circle / dt).round() as usize).min(samples.len());
    let w = (cfg.homing_window_s / dt).round() as usize;
    // Windows: the last `w` samples of each dwell, and the revolution between them.
    let measured: Vec<[f64; 3]> = samples.iter().map(|s| s.measured).collect();
    let metrics = revolution_metrics(&measured, &(i0..i1), w, centre, radius)?;
    let dpr: Vec<Vec<f64>> = (0..CHAINS)
        .map(|c| samples[i0..i1].iter().map(|s| s.delta_pr[c]).collect())
        .collect();
    let first = first_dlm_variation(&dpr).map_err(|e| PlanarError::Invalid(e.to_string()))?;
    Ok(CircleResult {
        metrics,
        first_dlm_variation: first,
        centre,
        radius,
        saturated,
        samples,
        revolution: i0..i1,
        window: w,
    })
}
