//! `controller`: the flatness feedforward/feedback of paper 001 (Eqs. 32–33) on the fused
//! state, from `setpoint` and `state_estimate` to the flat command on `task_command` (the
//! model inversion is `kinematics`; the law is the core's `tripod_3axis::motion_law`, run by
//! `limits::motion::Motion::step`). Every set-point is checked (`super::limits`: finite,
//! inside the workspace box, reachable within the APA strokes) and every refusal counted on
//! /diagnostics; the accepted target is approached at `slew_rate`, then through the C³
//! smoother (`reference_smoother_hz`: the law needs y⃛_ref). A stale estimate
//! (`stale_periods`) freezes the command; a NaN estimate (a sensor out of its range, flagged
//! by fusion) trips the guard to rest; the integral is frozen while `apa_driver` clamps
//! (anti-windup), and a clamp that lasts `saturation_periods` with an axis more than
//! `saturation_error` off trips the guard (following error: a miswired APA, whose error the
//! clamp holds inside `divergence_error`). K_fl (`node_k_fl_per_s`, below Table 1's 200 1/s
//! because of the DDS chain's delay) set live needs the loop model's gain margin. A divergence guard trips to the safe
//! state: the rest command (0 V on every APA), law and smoother reset; a new accepted
//! set-point re-arms it. On-target status on `on_target`; loop period and overruns on
//! `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::limits::motion::{Law as _, Motion};
use flexstage_core::motion_limits;
use flexstage_core::stages::tripod_3axis::flatness::{FlatnessGains, StateEstimate};
use flexstage_core::stages::tripod_3axis::motion_law::TripodLaw;
use flexstage_core::stages::tripod_3axis::params::ControllerParams;
use flexstage_msgs::{
    ActuatorState, DiagnosticArray, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand,
};
use nalgebra::Vector3;

use super::kinematics::{to_values, FLAT_AXES};
use super::limits::{self, TripodLimits, AXIS_NAMES};
use crate::loop_stats::LoopStats;
use crate::on_target_status::{motion_report, publish_every_tenth};
use crate::refusals::Refusals;
use crate::setpoint_guard::take_and_rearm;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, take_last, Rate, Shell};
use crate::NodeError;

pub(crate) fn validate(p: &ControllerParams) -> Result<(), String> {
    super::checked("controller", |n| p.validate_node(n))
}

/// The estimate in `m` if it has the nine finite values (z, θx, θy and two derivatives).
fn estimate(m: &SensorReadings) -> Option<StateEstimate> {
    (m.value.len() == 9 && m.value.iter().all(|v| v.is_finite())).then(|| {
        let g = |k: usize| Vector3::new(m.value[3 * k], m.value[3 * k + 1], m.value[3 * k + 2]);
        StateEstimate {
            x: g(0),
            xd: g(1),
            xdd: g(2),
        }
    })
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params, (mut p, mut version)) =
        Shell::start_controller(super::NAMESPACE, argv, validate, stop)?;
    let s = super::setup()?;
    let lim = params.limited(limits::new(&s, &p)?, &p, TripodLimits::live_check);
    let gains = FlatnessGains::new(&s.model)?;
    let mut law = TripodLaw::new(gains, &p)?;
    let mut m = Motion::new(&motion_limits!(&p)).map_err(NodeError::Core)?;
    m.guard_saturation(&p.saturation_error, p.saturation_periods)
        .map_err(NodeError::Core)?;
    let mut refusals = Refusals::default();
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let est_sub = sh.subscription::<SensorReadings>("state_estimate", &sensor_qos())?;
    let act_sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let status = sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?;
    let axes: Vec<String> = FLAT_AXES.iter().map(|a| a.to_string()).collect();
    let mut est: Option<StateEstimate> = None;
    let (mut since, mut stale_reported) = (0u32, false);
    let mut last: Option<Vec<f64>> = None;
    let mut rate = Rate::new(p.rate_hz);
    let mut stats = LoopStats::new(p.rate_hz);
    let mut k = 0u64;
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            law.retune(&np)?;
            m.retune(&motion_limits!(&np)).map_err(NodeError::Core)?;
            m.guard_saturation(&np.saturation_error, np.saturation_periods)
                .map_err(NodeError::Core)?;
            let gm = lim.margin(&np).unwrap_or(0.0);
            let msg = format!(
                "K_fl now {:?} 1/s (gain margin {gm:.3})",
                np.node_k_fl_per_s
            );
            sh.diagnose(t, DiagnosticStatus::OK, &msg, &[]);
            (p, version) = (np, nv);
        }
        let check = |raw: &PoseStamped| limits::setpoint(&lim, &p, raw).map(|v| v.to_vec());
        if take_and_rearm(&sh, t, &sp_sub, check, &mut refusals, (&mut m, &[0.0; 3])) {
            law.reset().map_err(NodeError::Core)?;
        }
        refusals.note_params(params.refused());
        refusals.report(&sh, t);
        if let Some(a) = take_last(&act_sub) {
            law.actuators_clamped = a.status.iter().any(|s| *s == ActuatorState::CLAMPED);
        }
        // Not active (lifecycle): no estimate taken (the loop holds), no command sent.
        let active = sh.active();
        let msg = take_last(&est_sub).filter(|_| active);
        // A NaN estimate is fusion's flag for a sensor out of its range: not measurable, so
        // the safe state (rest, inside every sensor's range) rather than a hold.
        let nan = msg
            .as_ref()
            .is_some_and(|e| e.value.iter().any(|v| v.is_nan()));
        let why = "not measurable (a sensor out of its range)";
        if nan
            && m.guard
                .update(&[0.0; 3], &[0.0; 3], Some(why.into()))
                .is_some()
        {
            let msg = format!("divergence guard tripped: {why}; safe state: rest command (0 V), law reset; a new set-point re-arms");
            sh.diagnose(t, DiagnosticStatus::ERROR, &msg, &[]);
            law.reset().map_err(NodeError::Core)?;
        }
        match msg.and_then(|e| estimate(&e)) {
            Some(e) => (est, since, stale_reported) = (Some(e), 0, false),
            None => since += 1,
        }
        let fresh = est.as_ref().filter(|_| since < p.stale_periods);
        if est.is_some() && fresh.is_none() && !stale_reported {
            let msg = format!("state estimate stale for {since} periods; holding the last command");
            sh.diagnose(t, DiagnosticStatus::WARN, &msg, &[]);
            stale_reported = true;
        }
        // The law's period follows a live `rate_hz` (the loop's pacing does not yet).
        let step = m
            .step(&mut law, fresh, 1.0 / p.rate_hz)
            .map_err(NodeError::Core)?;
        if let Some(why) = &step.tripped {
            sh.diagnose(t, DiagnosticStatus::ERROR, &format!("divergence guard tripped: {why}; safe state: rest command (0 V), law reset; a new set-point re-arms"), &[]);
        }
        if let Some(err) = &step.fault {
            sh.diagnose(t, DiagnosticStatus::ERROR, err, &[]);
        }
        if let Some(w) = step.command {
            last = Some(to_values(&w));
        }
        if let (true, Some(v)) = (active, &last) {
            sh.sent(cmd_pub.publish(TaskCommand {
                header: header(t, super::FRAME),
                axis: axes.clone(),
                value: v.clone(),
            }));
        }
        publish_every_tenth(&sh, &status, k, t, super::FRAME, &AXIS_NAMES, &m);
        if let Some(mut values) = stats.record(sh.tick(&mut rate)) {
            values.extend(motion_report(&m, &refusals));
            sh.diagnose(t, DiagnosticStatus::OK, "running", &values);
        }
        k += 1;
    }
    Ok(())
}
