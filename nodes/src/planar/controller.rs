//! `controller`: paper 000's closed-loop PID on the fused pose (or, in `semi_closed` mode, the
//! set-point passed through), from `setpoint` and `pose` to `task_command`. Every set-point is
//! checked (finite, workspace, soft limits, reachable by the PPCAs: `super::limits`); the
//! accepted target is approached at the slew-rate limit; the command is clamped to the hard
//! workspace; live gains are accepted only with the loop model's stability margin; a
//! divergence guard trips to the safe state (home, PID reset). Holds on stale pose data.
//! Per-axis on-target status on `on_target` and /diagnostics; refusals counted on /diagnostics.
//! The `servo.*` filters (notches on the command, a low-pass on the pose; docs/servo.md) are
//! applied per axis and rebuilt live without a bump. The `recorder.*` data recorder samples
//! each period (`super::data_recorder`; it also reads `wave_trigger`, and `actuator_command`
//! and `sensors` only while it records a signal of theirs).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::limits::motion::{Law as _, Motion};
use flexstage_core::motion_limits;
use flexstage_core::stages::planar_3dof::motion_law::PlanarLaw;
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_msgs::{
    ActuatorCommand, DiagnosticArray, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand,
};
use ros2_client::Publisher;

use super::data_recorder::{self, Inputs, PlanarRecorder};
use super::limits::{self, PlanarLimits, AXES};
use crate::lockstep::next_input;
use crate::on_target_status;
use crate::params::LiveParams;
use crate::refusals::Refusals;
use crate::setpoint_guard::take_and_rearm;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, Rate, Shell};
use crate::NodeError;
use flexstage_core::stages::planar_3dof::recorder_signals::PeriodSignals;

fn core_err(e: String) -> NodeError {
    NodeError::Core(e)
}

/// The servo filters in words, for /diagnostics.
fn servo_summary(p: &ControllerParams) -> String {
    let s = &p.servo;
    format!(
        "notch1 {:?} Hz, notch2 {:?} Hz, sensor low-pass {:?} Hz",
        s.notch1.frequency_hz, s.notch2.frequency_hz, s.sensor_lowpass.cutoff_hz
    )
}

/// Apply changed parameters `np` live: gains, servo filters (rebuilt only if changed), motion
/// limits; the new margin on /diagnostics.
fn retune(
    sh: &Shell,
    t: f64,
    (law, m): (&mut PlanarLaw, &mut Motion),
    lim: &PlanarLimits,
    np: &ControllerParams,
) -> Result<(), NodeError> {
    if law.retune(np).map_err(core_err)? {
        let msg = format!("servo filters now {}", servo_summary(np));
        sh.diagnose(t, DiagnosticStatus::OK, &msg, &[]);
    }
    m.retune(&motion_limits!(np)).map_err(core_err)?;
    let gm = lim.margin(np);
    sh.diagnose(
        t,
        DiagnosticStatus::OK,
        &format!(
            "gains now kp {} ki {} kd {} (gain margin {gm:.3})",
            np.kp, np.ki, np.kd
        ),
        &[],
    );
    Ok(())
}

/// The periodic "running" status on /diagnostics.
fn report(sh: &Shell, t: f64, dt: f64, late: (u64, f64), m: &Motion, refusals: &Refusals) {
    let on: Vec<String> = m.flags.iter().map(|f| f.to_string()).collect();
    sh.diagnose(
        t,
        DiagnosticStatus::OK,
        "running",
        &[
            ("period_s", format!("{dt:.6}")),
            ("overruns", late.0.to_string()),
            ("worst_late_s", format!("{:.6}", late.1)),
            ("on_target", on.join(",")),
            ("refused_total", refusals.count().to_string()),
            ("tripped", m.guard.tripped().is_some().to_string()),
        ],
    );
}

/// The data recorder on its inputs; its live check joins the limits' rule.
fn recorder(
    sh: &mut Shell,
    params: &LiveParams<ControllerParams>,
    lim: &PlanarLimits,
    p: &ControllerParams,
) -> Result<PlanarRecorder, NodeError> {
    let limits_rule = crate::params::live_rule(lim, p, PlanarLimits::live_check);
    params.set_rule(Box::new(move |q| {
        limits_rule(q).and_then(|_| data_recorder::check(q))
    }));
    let inputs = Inputs::new(
        sh.subscription::<DiagnosticArray>("wave_trigger", &reliable_qos())?,
        |sh| sh.subscription::<ActuatorCommand>("actuator_command", &reliable_qos()),
        |sh| sh.subscription::<SensorReadings>("sensors", &sensor_qos()),
    );
    PlanarRecorder::new(sh, inputs, &p.recorder)
}

/// What the recorder samples of a period: set-point, reference `r`, pose `y`, error,
/// command `c` (x, y [m], θz [rad] each).
fn period(m: &Motion, r: [f64; 3], y: [f64; 3], c: [f64; 3]) -> PeriodSignals {
    PeriodSignals {
        setpoint: [m.target[0], m.target[1], m.target[2]],
        reference: r,
        pose: y,
        error: [m.error[0], m.error[1], m.error[2]],
        command: c,
        ..Default::default()
    }
}

/// What the run loop publishes with.
struct Outputs {
    cmd: Publisher<TaskCommand>,
    status: Publisher<DiagnosticArray>,
}

impl Outputs {
    /// The task command `cmd` (if any) and, if `status`, the per-axis on-target status.
    fn publish(&self, sh: &Shell, t: f64, cmd: Option<[f64; 3]>, status: bool, m: &Motion) {
        if let Some(c) = cmd {
            sh.sent(self.cmd.publish(TaskCommand {
                header: header(t, "planar_3dof_home"),
                axis: AXES.iter().map(|s| s.to_string()).collect(),
                value: c.to_vec(),
            }));
        }
        if status {
            sh.sent(self.status.publish(DiagnosticArray {
                header: header(t, "planar_3dof_home"),
                status: on_target_status::statuses(&sh.namespace, &AXES, m),
            }));
        }
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let validate = |p: &ControllerParams| p.validate().map_err(|e| e.to_string());
    let (mut sh, params, (mut p, mut version)) =
        Shell::start_controller(super::NAMESPACE, argv, validate, stop)?;
    let lim = limits::new(&p)?;
    let mut rec = recorder(&mut sh, &params, &lim, &p)?;
    let dt = 1.0 / p.rate_hz;
    let mut law = PlanarLaw::new(&p, dt).map_err(core_err)?;
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let out = Outputs {
        cmd: sh.publisher::<TaskCommand>("task_command", &reliable_qos())?,
        status: sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?,
    };
    let mut m = Motion::new(&motion_limits!(&p)).map_err(core_err)?;
    let mut refusals = Refusals::default();
    let (mut pose, mut since_pose): (Option<[f64; 3]>, u32) = (None, 0);
    let (mut last_cmd, mut stale_reported) = ([0.0; 3], false);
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
            retune(&sh, t, (&mut law, &mut m), &lim, &np)?;
            rec.retune(&mut sh, t, &np.recorder)?;
            (p, version) = (np, nv);
        }
        let check = |raw: &PoseStamped| limits::setpoint(&lim, &p, raw).map(|v| v.to_vec());
        if take_and_rearm(&sh, t, &sp_sub, check, &mut refusals, (&mut m, &[0.0; 3])) {
            law.reset().map_err(core_err)?;
        }
        rec.take_inputs();
        rec.serve(&sh, t);
        refusals.note_params(params.refused());
        refusals.report(&sh, t);
        match pose_msg {
            Some(msg) => {
                pose = Some(super::from_pose(&msg));
                since_pose = 0;
                stale_reported = false;
            }
            None => since_pose += 1,
        }
        let fresh = pose.filter(|_| since_pose < p.stale_periods);
        let step = m.step(&mut law, fresh.as_ref(), dt).map_err(core_err)?;
        if let Some(why) = &step.tripped {
            sh.diagnose(t, DiagnosticStatus::ERROR, &format!("divergence guard tripped: {why}; safe state: home, PID reset; a new set-point re-arms"), &[]);
        }
        if fresh.is_none() && step.command.is_none() && !stale_reported && pose.is_some() {
            let msg = format!("pose stale for {since_pose} periods; holding the last command");
            sh.diagnose(t, DiagnosticStatus::WARN, &msg, &[]);
            stale_reported = true;
        }
        if let Some(c) = step.command {
            last_cmd = c;
        }
        let reference = [step.reference[0], step.reference[1], step.reference[2]];
        if let (Some(y), 0) = (pose, since_pose) {
            rec.sample(t, &period(&m, reference, y, last_cmd));
        }
        let send_cmd = active && (pose.is_some() || p.mode == "semi_closed");
        out.publish(&sh, t, send_cmd.then_some(last_cmd), k % 10 == 0, &m);
        worst_late = worst_late.max(late);
        if late > 0.5 * dt {
            overruns += 1;
        }
        if k % (p.rate_hz as u64 / 2).max(1) == 0 {
            report(&sh, t, dt, (overruns, worst_late), &m, &refusals);
        }
        k += 1;
    }
    Ok(())
}
