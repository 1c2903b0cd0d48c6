//! `controller`: paper 000's closed-loop PID on the fused pose (or, in `semi_closed` mode, the
//! set-point passed through), from `setpoint` and `pose` to `task_command`. Rejects NaN/Inf
//! and out-of-workspace set-points (the stage holds), holds on stale pose data, applies gain
//! changes from the parameter services live. Loop period and overruns on `/diagnostics`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::control::pid::PidGains;
use flexstage_core::stages::planar_3dof::controller::TaskController;
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_msgs::{DiagnosticStatus, PoseStamped, TaskCommand};

use crate::lockstep::next_input;
use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::NodeError;

fn gains(p: &ControllerParams) -> PidGains {
    PidGains {
        kp: p.kp,
        ki: p.ki,
        kd: p.kd,
        derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * p.derivative_filter_hz),
    }
}

/// Why a set-point is refused, or None.
fn refuse(p: &ControllerParams, sp: [f64; 3], raw: &PoseStamped) -> Option<String> {
    let q = &raw.pose.orientation;
    let all = [
        raw.pose.position.x,
        raw.pose.position.y,
        raw.pose.position.z,
        q.x,
        q.y,
        q.z,
        q.w,
    ];
    if all.iter().any(|v| !v.is_finite()) {
        return Some(format!(
            "set-point rejected: non-finite value in {all:?}; holding"
        ));
    }
    if sp[0].hypot(sp[1]) > p.max_offset_m || sp[2].abs() > p.max_rotation_rad {
        return Some(format!(
            "set-point rejected: ({:.3e} m, {:.3e} m, {:.3e} rad) is outside the workspace (|xy| ≤ {:.1e} m, |θ| ≤ {:.1e} rad from home); holding",
            sp[0], sp[1], sp[2], p.max_offset_m, p.max_rotation_rad
        ));
    }
    None
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<ControllerParams>(
        "controller",
        super::NAMESPACE,
        argv,
        |p| p.validate(),
        stop,
    )?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let dt = 1.0 / p.rate_hz;
    let mut ctrl = TaskController::new(gains(&p), p.output_lowpass_hz, dt)?;
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &reliable_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let cmd_pub = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let axes = vec!["x".to_string(), "y".into(), "theta_z".into()];
    let mut setpoint = [0.0; 3];
    let mut pose: Option<[f64; 3]> = None;
    let mut since_pose = 0u32;
    let mut last_cmd = [0.0; 3];
    let mut stale_reported = false;
    let mut rate = Rate::new(p.rate_hz);
    let (mut k, mut overruns, mut worst_late) = (0u64, 0u64, 0.0f64);
    while !sh.stopping() {
        // One period per pose (lockstep under sim time) or per wall-clock tick.
        let (pose_msg, late) = next_input(&sh, &pose_sub, &mut rate);
        // Not active (lifecycle): no pose taken (the PID holds), no command sent.
        let active = sh.active();
        let pose_msg = pose_msg.filter(|_| active);
        let t = match (&pose_msg, sh.use_sim_time()) {
            (Some(m), true) => m.header.stamp.as_secs(),
            _ => sh.now(),
        };
        let (np, nv) = params.get();
        if nv != version {
            ctrl.set_gains(gains(&np));
            sh.diagnose(
                t,
                DiagnosticStatus::OK,
                &format!("gains now kp {} ki {} kd {}", np.kp, np.ki, np.kd),
                &[],
            );
            (p, version) = (np, nv);
        }
        if let Some(m) = take_last(&sp_sub) {
            let sp = super::from_pose(&m);
            match refuse(&p, sp, &m) {
                Some(why) => sh.diagnose(t, DiagnosticStatus::WARN, &why, &[]),
                None => setpoint = sp,
            }
        }
        match pose_msg {
            Some(m) => {
                pose = Some(super::from_pose(&m));
                since_pose = 0;
                stale_reported = false;
            }
            None => since_pose += 1,
        }
        let cmd = if p.mode == "semi_closed" {
            Some(setpoint)
        } else if let (Some(y), true) = (pose, since_pose < p.stale_periods) {
            Some(ctrl.update(setpoint, y))
        } else {
            if !stale_reported && pose.is_some() {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!("pose stale for {since_pose} periods; holding the last command"),
                    &[],
                );
                stale_reported = true;
            }
            None
        };
        if let Some(c) = cmd {
            last_cmd = c;
        }
        if active && (pose.is_some() || p.mode == "semi_closed") {
            sh.sent(cmd_pub.publish(TaskCommand {
                header: header(t, "planar_3dof_home"),
                axis: axes.clone(),
                value: last_cmd.to_vec(),
            }));
        }
        worst_late = worst_late.max(late);
        if late > 0.5 * dt {
            overruns += 1;
        }
        if k % (p.rate_hz as u64 / 2) == 0 {
            sh.diagnose(
                t,
                DiagnosticStatus::OK,
                "running",
                &[
                    ("period_s", format!("{dt:.6}")),
                    ("overruns", overruns.to_string()),
                    ("worst_late_s", format!("{worst_late:.6}")),
                ],
            );
        }
        k += 1;
    }
    Ok(())
}
