//! `controller`: PID on the encoder pose, from `setpoint` (position.x) and `pose` to
//! `task_command` (force on x [N]). Gains: Ziegler–Nichols on the simulated loop at this node's
//! rate and assumed loop delay, found at start-up (paper 003's procedure), or given `kp/ki/kd`.
//! Every set-point is checked (`super::limits`: finite, ±`max_offset_m`, soft limits, the
//! stroke); the accepted target is approached at `slew_rate`; live gains need the loop model's
//! margin; a divergence guard trips to the safe state (force zero: the coil current off, the
//! flexures return the head home; PID reset). Stale pose → hold. On-target status on
//! `on_target` and /diagnostics; every refusal counted on /diagnostics.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::control::pid::PidGains;
use flexstage_core::limits::motion::{Law as _, Motion};
use flexstage_core::motion_limits;
use flexstage_core::stages::dfm_1dof::motion_law::DfmLaw;
use flexstage_core::stages::dfm_1dof::params::ControllerParams;
use flexstage_core::stages::dfm_1dof::ziegler_nichols::{classic_pid, find_ultimate_gain};
use flexstage_core::stages::dfm_1dof::DfmSetup;
use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, PoseStamped, TaskCommand};

use super::limits::{self, DfmLimits};
use crate::lockstep::next_input;
use crate::on_target_status::statuses;
use crate::pose_axes::{from_pose, Axis};
use crate::refusals::Refusals;
use crate::setpoint_guard::take_and_rearm;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, Rate, Shell};
use crate::NodeError;

fn validate(p: &ControllerParams) -> Result<(), String> {
    super::check_section(|all| all.controller = p.clone())
}

/// The start-up gains: the file's, or Ziegler–Nichols on the simulated loop as this node will
/// run it (its rate and the assumed DDS delay) when the file gives none.
fn start_gains(sh: &Shell, s: &DfmSetup, p: &ControllerParams) -> Result<PidGains, NodeError> {
    if !(p.kp == 0.0 && p.ki == 0.0 && p.kd == 0.0) {
        return Ok(PidGains {
            kp: p.kp,
            ki: p.ki,
            kd: p.kd,
            derivative_filter_s: 0.0,
        });
    }
    let mut s = s.clone();
    s.params.controller = p.clone();
    s.params.controller.sample_time = 1.0 / p.rate_hz;
    s.params.controller.loop_delay_samples = p.assumed_delay_periods;
    let u = find_ultimate_gain(&s, 0)?;
    let g = classic_pid(&u, s.params.controller.derivative_filter_ratio);
    sh.diagnose(0.0, DiagnosticStatus::OK, &format!("Ziegler–Nichols at {} Hz, delay {} periods: K_u {:.0} N/m, T_u {:.4} s → kp {:.0} ki {:.0} kd {:.2}", p.rate_hz, p.assumed_delay_periods, u.ku, u.tu, g.kp, g.ki, g.kd), &[]);
    Ok(g)
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params, (mut p, mut version)) =
        Shell::start_controller(super::NAMESPACE, argv, validate, stop)?;
    let s = super::setup()?;
    let lim = limits::new(&s, &p, start_gains(&sh, &s, &p)?)?;
    let lim = params.limited(lim, &p, DfmLimits::live_check);
    let mut law = DfmLaw::new(&lim, &s, &p);
    let ts = law.period_s();
    let mut m = Motion::new(&motion_limits!(&p)).map_err(NodeError::Core)?;
    let mut refusals = Refusals::default();
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let cmd = sh.publisher::<TaskCommand>("task_command", &reliable_qos())?;
    let status = sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?;
    let (mut y, mut since, mut last) = (None::<f64>, 0u32, 0.0);
    let mut rate = Rate::new(p.rate_hz);
    let mut k = 0u64;
    while !sh.stopping() {
        let t = k as f64 * ts;
        let (np, nv) = params.get();
        if nv != version {
            law.retune(&np);
            m.retune(&motion_limits!(&np)).map_err(NodeError::Core)?;
            let (gm, g) = (lim.margin(&np), lim.gains(&np));
            let msg = format!(
                "gains now kp {} ki {} kd {} (gain margin {gm:.3})",
                g.kp, g.ki, g.kd
            );
            sh.diagnose(t, DiagnosticStatus::OK, &msg, &[]);
            (p, version) = (np, nv);
        }
        let check = |raw: &PoseStamped| limits::setpoint(&lim, &p, raw).map(|x| vec![x]);
        let arm = (&mut m, &[0.0][..]);
        if take_and_rearm(&sh, t, &sp_sub, check, &mut refusals, arm) {
            law.reset().map_err(NodeError::Core)?;
        }
        refusals.note_params(params.refused());
        refusals.report(&sh, t);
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
            Some(msg) => {
                y = Some(from_pose(&[Axis::X], &msg.pose)[0]);
                since = 0;
            }
            None => since += 1,
        }
        let fresh = y.filter(|_| since < p.stale_periods);
        let step = m
            .step(&mut law, fresh.as_ref(), ts)
            .map_err(NodeError::Core)?;
        if let Some(why) = &step.tripped {
            sh.diagnose(t, DiagnosticStatus::ERROR, &format!("divergence guard tripped: {why}; safe state: force zero, PID reset; a new set-point re-arms"), &[]);
        }
        if let Some(f) = step.command {
            last = f;
        }
        if active && y.is_some() {
            sh.sent(cmd.publish(TaskCommand {
                header: header(stamp, "home"),
                axis: vec!["x".into()],
                value: vec![last],
            }));
        }
        if k % 20 == 0 {
            sh.sent(status.publish(DiagnosticArray {
                header: header(stamp, "home"),
                status: statuses(&sh.namespace, &["x"], &m),
            }));
        }
        if k % (p.rate_hz as u64 / 2).max(1) == 0 {
            let values = [
                ("on_target", m.flags[0].to_string()),
                ("refused_total", refusals.count().to_string()),
                ("tripped", m.guard.tripped().is_some().to_string()),
            ];
            sh.diagnose(t, DiagnosticStatus::OK, "running", &values);
        }
        k += 1;
    }
    Ok(())
}
