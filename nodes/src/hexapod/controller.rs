//! `controller`: the outer pose loop of the hexapod node set (the law is the core's
//! `hexapod_6dof::pose_loop`, run by `limits::motion::Motion::step`). The pose command is the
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
//! `command_clamped_periods` on /diagnostics. A clamp — this one, or a leg the valve driver
//! reports clamped (`actuator_state`) — that lasts `saturation_periods` with an axis more
//! than `saturation_error` off trips the guard (following error: a miswired valve whose own
//! leg loop runs away). On-target status on `on_target`; loop period and overruns on
//! `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::limits::motion::{Law as _, Motion};
use flexstage_core::motion_limits;
use flexstage_core::stages::hexapod_6dof::params::ControllerParams;
use flexstage_core::stages::hexapod_6dof::pose_loop::PoseLoop;
use flexstage_msgs::{
    ActuatorState, DiagnosticArray, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand,
};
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

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params, (mut p, mut version)) =
        Shell::start_controller(super::NAMESPACE, argv, validate, stop)?;
    let s = super::setup()?;
    let lim = params.limited(limits::new(&s, &p)?, &p, HexapodLimits::live_check);
    let dt = s.dt_s();
    let mut margin = lim.setpoint_margin(&p).map_err(NodeError::Params)?;
    let (mut clamped_periods, mut was_clamped) = (0u64, false);
    let mut m = Motion::new(&motion_limits!(&p)).map_err(NodeError::Core)?;
    m.guard_saturation(&p.saturation_error, p.saturation_periods)
        .map_err(NodeError::Core)?;
    let mut law = PoseLoop::new(&lim, &p);
    let mut refusals = Refusals::default();
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let coarse_sub = sh.subscription::<SensorReadings>("coarse_axis", &sensor_qos())?;
    let legs_sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let status = sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?;
    let axes: Vec<String> = super::AXIS_NAMES.iter().map(|a| a.to_string()).collect();
    let mut pose: Option<Vector6<f64>> = None;
    let (mut since, mut stale_reported) = (0u32, false);
    let mut rate = Rate::new(1.0 / dt);
    let mut stats = LoopStats::new(1.0 / dt);
    let mut k = 0u64;
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            law.retune(&np);
            m.retune(&motion_limits!(&np)).map_err(NodeError::Core)?;
            m.guard_saturation(&np.saturation_error, np.saturation_periods)
                .map_err(NodeError::Core)?;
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
            law.reset().map_err(NodeError::Core)?;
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
                law.coarse = Vector6::new(e[0], e[1], e[2], 0.0, 0.0, 0.0);
            }
        }
        if let Some(a) = take_last(&legs_sub) {
            law.legs_clamped = a.status.iter().any(|s| *s == ActuatorState::CLAMPED);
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
        let step = m.step(&mut law, fresh, dt).map_err(NodeError::Core)?;
        if let Some(why) = &step.tripped {
            let msg = format!("divergence guard tripped: {why}; safe state: home command (legs at the operating pressure), integral reset; a new set-point re-arms");
            sh.diagnose(t, DiagnosticStatus::ERROR, &msg, &[]);
        }
        let (cmd, clamped) = (step.command.unwrap_or_else(Vector6::zeros), step.clamped);
        clamped_periods += u64::from(clamped && active);
        if clamped && active && !was_clamped {
            let msg = format!("pose command {:?} clamped to the legs' strokes less travel_margin_pa; integral held ({clamped_periods} periods clamped so far)", cmd.as_slice());
            sh.diagnose(t, DiagnosticStatus::WARN, &msg, &[]);
        }
        was_clamped = clamped && active;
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
