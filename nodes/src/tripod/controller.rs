//! `controller`: the flatness feedforward/feedback of paper 001 (Eqs. 32–33) on the fused
//! state, from `setpoint` and `state_estimate` to the flat command on `task_command` (the
//! model inversion is `kinematics`). Step set-points pass the C³ smoother
//! (`reference_smoother_hz`): the law needs y⃛_ref. NaN/Inf and out-of-workspace set-points are
//! refused with the reason (the stage holds); a stale estimate (`stale_periods`) freezes the
//! command; the integral is frozen while `apa_driver` clamps (anti-windup). K_fl
//! (`node_k_fl_per_s`, below Table 1's 200 1/s because of the DDS chain's delay) set through
//! the parameter services takes effect live. Loop period and overruns on `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::tripod_3axis::flatness::{
    FlatnessController, FlatnessGains, StateEstimate,
};
use flexstage_core::stages::tripod_3axis::params::ControllerParams;
use flexstage_core::stages::tripod_3axis::reference::C3Smoother;
use flexstage_msgs::{ActuatorState, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand};
use nalgebra::Vector3;

use super::kinematics::{to_values, FLAT_AXES};
use crate::loop_stats::LoopStats;
use crate::setpoint_guard;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, take_last, Rate, Shell};
use crate::NodeError;

pub(crate) fn validate(p: &ControllerParams) -> Result<(), String> {
    super::checked("controller", |n| p.validate_node(n))
}

fn law(gains: FlatnessGains, p: &ControllerParams) -> Result<FlatnessController, NodeError> {
    FlatnessController::new(gains, p.node_k_fl_per_s).map_err(NodeError::from)
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<ControllerParams>("controller", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let s = super::setup()?;
    let gains = FlatnessGains::new(&s.model)?;
    let dt = 1.0 / p.rate_hz;
    let mut ctrl = law(gains, &p)?;
    let mut smoother = C3Smoother::new(p.reference_smoother_hz, dt)?;
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let est_sub = sh.subscription::<SensorReadings>("state_estimate", &sensor_qos())?;
    let act_sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let axes: Vec<String> = FLAT_AXES.iter().map(|a| a.to_string()).collect();
    let mut target = Vector3::zeros();
    let mut est: Option<StateEstimate> = None;
    let (mut since, mut stale_reported, mut clamped) = (0u32, false, false);
    let mut last: Option<Vec<f64>> = None;
    let mut rate = Rate::new(p.rate_hz);
    let mut stats = LoopStats::new(p.rate_hz);
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            ctrl = law(gains, &np)?;
            sh.diagnose(
                t,
                DiagnosticStatus::OK,
                &format!("K_fl now {:?} 1/s", np.node_k_fl_per_s),
                &[],
            );
            (p, version) = (np, nv);
        }
        if let Some(m) = take_last(&sp_sub) {
            match setpoint_guard::check(&m, &super::AXES, &p.workspace_min, &p.workspace_max) {
                Ok(v) => target = Vector3::new(v[0], v[1], v[2]),
                Err(why) => sh.diagnose(t, DiagnosticStatus::WARN, &why, &[]),
            }
        }
        if let Some(m) = take_last(&act_sub) {
            clamped = m.status.iter().any(|s| *s == ActuatorState::CLAMPED);
        }
        // Not active (lifecycle): no estimate taken (the loop holds), no command sent.
        let active = sh.active();
        match take_last(&est_sub).filter(|_| active) {
            Some(m) if m.value.len() == 9 && m.value.iter().all(|v| v.is_finite()) => {
                let g =
                    |k: usize| Vector3::new(m.value[3 * k], m.value[3 * k + 1], m.value[3 * k + 2]);
                est = Some(StateEstimate {
                    x: g(0),
                    xd: g(1),
                    xdd: g(2),
                });
                since = 0;
                stale_reported = false;
            }
            _ => since += 1,
        }
        // The reference advances every period (its smoother is the set-point's clock).
        let r = smoother.update(&target);
        match est {
            Some(e) if since < p.stale_periods => match ctrl.flat_command(dt, &r, &e, !clamped) {
                Ok(w) => last = Some(to_values(&w)),
                Err(e) => sh.diagnose(t, DiagnosticStatus::ERROR, &e.to_string(), &[]),
            },
            Some(_) if !stale_reported => {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!("state estimate stale for {since} periods; holding the last command"),
                    &[],
                );
                stale_reported = true;
            }
            _ => {}
        }
        if let (true, Some(v)) = (active, &last) {
            sh.sent(cmd_pub.publish(TaskCommand {
                header: header(t, super::FRAME),
                axis: axes.clone(),
                value: v.clone(),
            }));
        }
        if let Some(values) = stats.record(sh.tick(&mut rate)) {
            sh.diagnose(t, DiagnosticStatus::OK, "running", &values);
        }
    }
    Ok(())
}
