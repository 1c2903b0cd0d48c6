//! `controller`: the outer pose loop of the hexapod node set. The pose command is the
//! set-point plus the integral of the probe-measured pose error,
//! Δ_cmd = Δ_sp + k_i·∫(Δ_sp − Δ_meas) dt (`pose_gain_per_s`), on `task_command`; the leg loops
//! inside it run in `hydraulic_valve_driver`. With `coarse_correction` the coarse axis'
//! measured error (topic `coarse_axis`) is subtracted from the translation set-point — the
//! fine-feed correction of paper 002 Sec. 7. NaN/Inf and out-of-workspace set-points are
//! refused with the reason (the stage holds); a stale pose (`stale_periods`) freezes the
//! integral and holds the command. Loop period and overruns on `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::params::ControllerParams;
use flexstage_msgs::{DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand};
use nalgebra::Vector6;

use crate::loop_stats::LoopStats;
use crate::pose_axes::from_pose;
use crate::setpoint_guard;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, take_last, Rate, Shell};
use crate::NodeError;

pub(crate) fn validate(p: &ControllerParams) -> Result<(), String> {
    super::validate_in(|h| h.controller = p.clone())
}

/// Workspace box of the set-points [m, rad].
fn limits(p: &ControllerParams) -> ([f64; 6], [f64; 6]) {
    let (t, r) = (p.max_translation_m, p.max_rotation_rad);
    ([-t, -t, -t, -r, -r, -r], [t, t, t, r, r, r])
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<ControllerParams>("controller", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let s = super::setup()?;
    let dt = s.dt_s();
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let coarse_sub = sh.subscription::<SensorReadings>("coarse_axis", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let axes: Vec<String> = super::AXIS_NAMES.iter().map(|a| a.to_string()).collect();
    let (mut sp, mut integral, mut coarse) = (Vector6::zeros(), Vector6::zeros(), Vector6::zeros());
    let mut pose: Option<Vector6<f64>> = None;
    let (mut since, mut stale_reported) = (0u32, false);
    let mut rate = Rate::new(1.0 / dt);
    let mut stats = LoopStats::new(1.0 / dt);
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            sh.diagnose(
                t,
                DiagnosticStatus::OK,
                &format!("pose_gain_per_s now {}", np.pose_gain_per_s),
                &[],
            );
            (p, version) = (np, nv);
        }
        let (lo, hi) = limits(&p);
        if let Some(m) = take_last(&sp_sub) {
            match setpoint_guard::check(&m, &super::AXES, &lo, &hi) {
                Ok(v) => sp = Vector6::from_fn(|i, _| v[i]),
                Err(why) => sh.diagnose(t, DiagnosticStatus::WARN, &why, &[]),
            }
        }
        if let Some(m) = take_last(&coarse_sub) {
            // Values 6..9: the error as the machine's scales measure it [m].
            if let Some(e) = m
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
            Some(m) => {
                pose = Some(Vector6::from_iterator(from_pose(&super::AXES, &m.pose)));
                since = 0;
                stale_reported = false;
            }
            None => since += 1,
        }
        let target = if p.coarse_correction { sp - coarse } else { sp };
        match pose {
            Some(y) if since < p.stale_periods => {
                integral += (target - y) * (p.pose_gain_per_s * dt);
                // Anti-windup: the correction never exceeds the workspace itself.
                for i in 0..6 {
                    integral[i] = integral[i].clamp(lo[i], hi[i]);
                }
            }
            Some(_) if !stale_reported => {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!("pose stale for {since} periods; holding the last command"),
                    &[],
                );
                stale_reported = true;
            }
            _ => {}
        }
        if active && pose.is_some() {
            sh.sent(cmd_pub.publish(TaskCommand {
                header: header(t, super::FRAME),
                axis: axes.clone(),
                value: (target + integral).iter().copied().collect(),
            }));
        }
        if let Some(values) = stats.record(sh.tick(&mut rate)) {
            sh.diagnose(t, DiagnosticStatus::OK, "running", &values);
        }
    }
    Ok(())
}
