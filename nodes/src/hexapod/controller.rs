//! `controller`: the outer pose loop of the hexapod node set. The pose command is the
//! reference plus the integral of the probe-measured pose error,
//! Δ_cmd = Δ_ref + k_i·∫(Δ_ref − Δ_meas) dt (`pose_gain_per_s`), on `task_command`; the leg loops
//! inside it run in `hydraulic_valve_driver`. Every set-point is checked (`super::limits`:
//! finite, inside the workspace box, every leg inside its stroke less `travel_margin_pa`) and
//! every refusal counted on /diagnostics; the reference Δ_ref follows the accepted target at
//! `slew_rate`. With `coarse_correction` the coarse axis' measured error (topic `coarse_axis`)
//! is subtracted from the translation reference — the fine-feed correction of paper 002
//! Sec. 7. A stale pose (`stale_periods`) freezes the integral and holds the command; a NaN
//! pose (a probe out of its range, flagged by fusion) trips the guard to home. A live
//! `pose_gain_per_s` needs the loop model's gain margin. A divergence guard trips to the safe
//! state: the home command (every leg at `bias_pressure_pa`), integral reset; a new accepted
//! set-point re-arms it. Accepted set-points keep the model's margin inside the box (the loop's
//! overshoot and the probe noise); the pose command is clamped so that every leg stays
//! `travel_margin_pa` inside its stroke (the integral holds while it clamps), counted as
//! `command_clamped_periods` on /diagnostics. On-target status on `on_target`; loop period and
//! overruns on `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::limits::hexapod::workspace;
use flexstage_core::limits::motion::{Motion, MotionLimits};
use flexstage_core::stages::hexapod_6dof::params::ControllerParams;
use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand};
use nalgebra::Vector6;

use super::limits::{self, HexapodLimits, AXIS_NAMES};
use crate::loop_stats::LoopStats;
use crate::on_target_status::{motion_report, publish_every_tenth};
use crate::pose_axes::from_pose;
use crate::refusals::Refusals;
use crate::setpoint_guard::take_and_rearm;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, take_last, Rate, Shell};
use crate::NodeError;

pub(crate) fn validate(p: &ControllerParams) -> Result<(), String> {
    super::validate_in(|h| h.controller = p.clone())
}

fn motion_limits(p: &ControllerParams) -> MotionLimits<'_> {
    MotionLimits {
        slew_rate: &p.slew_rate,
        window: &p.on_target_window,
        settle_time_s: p.settle_time_s,
        divergence_error: &p.divergence_error,
        divergence_periods: p.divergence_periods,
    }
}

/// One period of the pose loop: the command (home while tripped, the safe state) and whether
/// it was clamped to the legs' usable strokes. `fresh` is the pose if it is not stale;
/// `target` is the slewed reference with the coarse correction.
fn command(
    (sh, lim): (&Shell, &HexapodLimits),
    (t, dt): (f64, f64),
    p: &ControllerParams,
    fresh: Option<&Vector6<f64>>,
    target: &Vector6<f64>,
    (m, integral): (&mut Motion, &mut Vector6<f64>),
) -> (Vector6<f64>, bool) {
    if m.guard.tripped().is_some() {
        return (Vector6::zeros(), false);
    }
    let before = *integral;
    if let Some(y) = fresh {
        for i in 0..6 {
            m.error[i] = m.target[i] - y[i];
        }
        let r = m.slew.reference();
        let track: Vec<f64> = (0..6).map(|i| r[i] - y[i]).collect();
        let pose: [f64; 6] = std::array::from_fn(|i| y[i]);
        // A NaN pose is fusion's flag for a probe out of its range: the platform left the
        // probes' range, so home (inside it) is where the readings come back.
        let outside = match y.iter().all(|v| v.is_finite()) {
            true => HexapodLimits::outside(p, &pose),
            false => Some("not measurable (a probe out of its range)".into()),
        };
        if let Some(why) = m.guard.update(&track, outside) {
            let msg = format!("divergence guard tripped: {why}; safe state: home command (legs at the operating pressure), integral reset; a new set-point re-arms");
            sh.diagnose(t, DiagnosticStatus::ERROR, &msg, &[]);
            *integral = Vector6::zeros();
            return (Vector6::zeros(), false);
        }
        *integral += (target - y) * (p.pose_gain_per_s * dt);
        // Anti-windup: the correction never exceeds the workspace itself.
        let (lo, hi) = workspace(p);
        for i in 0..6 {
            integral[i] = integral[i].clamp(lo[i], hi[i]);
        }
    }
    let cmd = target + *integral;
    match lim.clamp_command(p, &std::array::from_fn(|i| cmd[i])) {
        // Clamped: the integral holds (it would only wind up against the stroke's end).
        Some(c) => {
            *integral = before;
            (Vector6::from(c), true)
        }
        None => (cmd, false),
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<ControllerParams>("controller", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let s = super::setup()?;
    let lim = limits::new(&s, &p)?;
    params.set_rule(crate::params::live_rule(
        &lim,
        &p,
        HexapodLimits::live_check,
    ));
    let dt = s.dt_s();
    let mut margin = lim.setpoint_margin(&p).map_err(NodeError::Params)?;
    let (mut clamped_periods, mut was_clamped) = (0u64, false);
    let mut m = Motion::new(&motion_limits(&p)).map_err(NodeError::Core)?;
    let mut refusals = Refusals::default();
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let coarse_sub = sh.subscription::<SensorReadings>("coarse_axis", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let status = sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?;
    let axes: Vec<String> = super::AXIS_NAMES.iter().map(|a| a.to_string()).collect();
    let (mut integral, mut coarse) = (Vector6::zeros(), Vector6::zeros());
    let mut pose: Option<Vector6<f64>> = None;
    let (mut since, mut stale_reported) = (0u32, false);
    let mut rate = Rate::new(1.0 / dt);
    let mut stats = LoopStats::new(1.0 / dt);
    let mut k = 0u64;
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            m.retune(&motion_limits(&np)).map_err(NodeError::Core)?;
            // The live rule checked it; the start-up margin stays if it ever fails here.
            margin = lim.setpoint_margin(&np).unwrap_or(margin);
            let gm = lim.margin(&np).unwrap_or(0.0);
            let msg = format!(
                "pose_gain_per_s now {} 1/s (gain margin {gm:.3})",
                np.pose_gain_per_s
            );
            sh.diagnose(t, DiagnosticStatus::OK, &msg, &[]);
            (p, version) = (np, nv);
        }
        let check =
            |raw: &PoseStamped| limits::setpoint(&lim, &p, &margin, raw).map(|v| v.to_vec());
        if take_and_rearm(&sh, t, &sp_sub, check, &mut refusals, (&mut m, &[0.0; 6])) {
            integral = Vector6::zeros();
        }
        refusals.note_params(params.refused());
        refusals.report(&sh, t);
        if let Some(msg) = take_last(&coarse_sub) {
            // Values 6..9: the error as the machine's scales measure it [m].
            if let Some(e) = msg
                .value
                .get(6..9)
                .filter(|e| e.iter().all(|v| v.is_finite()))
            {
                coarse = Vector6::new(e[0], e[1], e[2], 0.0, 0.0, 0.0);
            }
        }
        // Not active (lifecycle): no pose taken (the integral holds), no command sent.
        let active = sh.active();
        match take_last(&pose_sub).filter(|_| active) {
            Some(msg) => {
                pose = Some(Vector6::from_iterator(from_pose(&super::AXES, &msg.pose)));
                (since, stale_reported) = (0, false);
            }
            None => since += 1,
        }
        let fresh = pose.as_ref().filter(|_| since < p.stale_periods);
        if pose.is_some() && fresh.is_none() && !stale_reported {
            let msg = format!("pose stale for {since} periods; holding the last command");
            sh.diagnose(t, DiagnosticStatus::WARN, &msg, &[]);
            stale_reported = true;
        }
        let r = Vector6::from_row_slice(m.slew.step(&m.target, dt));
        let target = if p.coarse_correction { r - coarse } else { r };
        let (cmd, clamped) = command(
            (&sh, &lim),
            (t, dt),
            &p,
            fresh,
            &target,
            (&mut m, &mut integral),
        );
        clamped_periods += u64::from(clamped && active);
        if clamped && active && !was_clamped {
            let msg = format!("pose command {:?} clamped to the legs' strokes less travel_margin_pa; integral held ({clamped_periods} periods clamped so far)", cmd.as_slice());
            sh.diagnose(t, DiagnosticStatus::WARN, &msg, &[]);
        }
        was_clamped = clamped && active;
        m.flags = match fresh.is_some() && m.guard.tripped().is_none() {
            true => m.on_target.update(&m.error, m.slew.arrived(&m.target), dt),
            false => m.on_target.update(&[f64::NAN; 6], false, dt),
        };
        if active && pose.is_some() {
            sh.sent(cmd_pub.publish(TaskCommand {
                header: header(t, super::FRAME),
                axis: axes.clone(),
                value: cmd.iter().copied().collect(),
            }));
        }
        publish_every_tenth(&sh, &status, k, t, super::FRAME, &AXIS_NAMES, &m);
        if let Some(mut values) = stats.record(sh.tick(&mut rate)) {
            values.extend(motion_report(&m, &refusals));
            values.push(("command_clamped_periods", clamped_periods.to_string()));
            sh.diagnose(t, DiagnosticStatus::OK, "running", &values);
        }
        k += 1;
    }
    Ok(())
}
