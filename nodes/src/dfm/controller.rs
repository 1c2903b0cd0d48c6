//! `controller`: PID on the encoder pose, from `setpoint` (position.x) and `pose` to
//! `task_command` (force on x [N]). Gains: Ziegler–Nichols on the simulated loop at this node's
//! rate and assumed loop delay, found at start-up (paper 003's procedure), or given `kp/ki/kd`.
//! Set-points beyond the ±10 mm travel or NaN are rejected (the stage holds); stale pose → hold.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::control::pid::PidGains;
use flexstage_core::stages::dfm_1dof::controller::{DfmController, Step};
use flexstage_core::stages::dfm_1dof::params::ControllerParams;
use flexstage_core::stages::dfm_1dof::ziegler_nichols::{classic_pid, find_ultimate_gain};
use flexstage_msgs::{DiagnosticStatus, PoseStamped, TaskCommand};

use crate::lockstep::next_input;
use crate::pose_axes::{from_pose, Axis};
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, take_last, Rate, Shell};
use crate::NodeError;

fn validate(p: &ControllerParams) -> Result<(), String> {
    super::check_section(|all| all.controller = p.clone())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<ControllerParams>("controller", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let mut s = super::setup()?;
    // ZN on the simulated loop as this node will run it: its rate and the assumed DDS delay.
    let ts = 1.0 / p.rate_hz;
    s.params.controller = p.clone();
    s.params.controller.sample_time = ts;
    s.params.controller.loop_delay_samples = p.assumed_delay_periods;
    let gains = if p.kp == 0.0 && p.ki == 0.0 && p.kd == 0.0 {
        let u = find_ultimate_gain(&s, 0)?;
        let g = classic_pid(&u, s.params.controller.derivative_filter_ratio);
        sh.diagnose(0.0, DiagnosticStatus::OK, &format!("Ziegler–Nichols at {} Hz, delay {} periods: K_u {:.0} N/m, T_u {:.4} s → kp {:.0} ki {:.0} kd {:.2}", p.rate_hz, p.assumed_delay_periods, u.ku, u.tu, g.kp, g.ki, g.kd), &[]);
        g
    } else {
        PidGains {
            kp: p.kp,
            ki: p.ki,
            kd: p.kd,
            derivative_filter_s: 0.0,
        }
    };
    let chain = s.chain();
    let travel = s.model.travel;
    let mut ctrl = DfmController::pid(gains, ts, chain.max_force(), travel);
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let cmd = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let (mut setpoint, mut y, mut since, mut last) = (0.0, None::<f64>, 0u32, 0.0);
    let mut rate = Rate::new(p.rate_hz);
    let mut k = 0u64;
    while !sh.stopping() {
        let t = k as f64 * ts;
        let (np, nv) = params.get();
        if nv != version {
            ctrl = DfmController::pid(
                PidGains {
                    kp: np.kp,
                    ki: np.ki,
                    kd: np.kd,
                    derivative_filter_s: 0.0,
                },
                ts,
                chain.max_force(),
                travel,
            );
            (p, version) = (np, nv);
        }
        if let Some(m) = take_last(&sp_sub) {
            let x = m.pose.position.x;
            if !x.is_finite() {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    "set-point rejected: non-finite position.x; holding",
                    &[],
                );
            } else if x.abs() > travel {
                sh.diagnose(t, DiagnosticStatus::WARN, &format!("set-point rejected: x = {:.3} mm is outside the ±{:.1} mm travel (outside the workspace); holding", x * 1e3, travel * 1e3), &[]);
            } else {
                setpoint = x;
            }
        }
        let (pose_msg, _) = next_input(&sh, &pose_sub, &mut rate);
        // Not active (lifecycle): no pose taken (the loop holds), no command sent.
        let active = sh.active();
        let pose_msg = pose_msg.filter(|_| active);
        // Lockstep: the command answers the pose's step, so it carries the pose's stamp.
        let stamp = match (&pose_msg, sh.use_sim_time()) {
            (Some(m), true) => m.header.stamp.as_secs(),
            _ => t,
        };
        match pose_msg {
            Some(m) => {
                y = Some(from_pose(&[Axis::X], &m.pose)[0]);
                since = 0;
            }
            None => since += 1,
        }
        if let (Some(yy), true) = (y, since < p.stale_periods) {
            last = ctrl.update(t, &Step(setpoint), yy);
        }
        if active && y.is_some() {
            sh.sent(cmd.publish(TaskCommand {
                header: header(stamp, "home"),
                axis: vec!["x".into()],
                value: vec![last],
            }));
        }
        k += 1;
    }
    Ok(())
}
