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

use flexstage_core::control::pid::PidGains;
use flexstage_core::limits::motion::{Motion, MotionLimits};
use flexstage_core::stages::planar_3dof::controller::TaskController;
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_msgs::{
    ActuatorCommand, DiagnosticArray, DiagnosticStatus, PoseStamped, SensorReadings, TaskCommand,
};
use ros2_client::Publisher;

use super::data_recorder::{self, Inputs, Period, PlanarRecorder};
use super::limits::{self, PlanarLimits, AXES};
use crate::lockstep::next_input;
use crate::params::LiveParams;
use crate::refusals::Refusals;
use crate::shell::{header, reliable_qos, sensor_qos, setpoint_qos, Rate, Shell};
use crate::NodeError;
use crate::{on_target_status, setpoint_guard};

fn gains(p: &ControllerParams) -> PidGains {
    PidGains {
        kp: p.kp,
        ki: p.ki,
        kd: p.kd,
        derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * p.derivative_filter_hz),
    }
}

fn core_err(e: String) -> NodeError {
    NodeError::Core(e)
}

/// A fresh controller for `p` (PID reset) with `p`'s servo filters on.
fn controller(p: &ControllerParams, dt: f64) -> Result<TaskController, NodeError> {
    let mut c = TaskController::new(gains(p), p.output_lowpass_hz, dt)
        .map_err(|e| NodeError::Core(e.to_string()))?;
    c.set_filters(p.servo_filters().map_err(core_err)?)
        .map_err(|e| NodeError::Core(e.to_string()))?;
    Ok(c)
}

/// The servo filters in words, for /diagnostics.
fn servo_summary(p: &ControllerParams) -> String {
    let s = &p.servo;
    format!(
        "notch1 {:?} Hz, notch2 {:?} Hz, sensor low-pass {:?} Hz",
        s.notch1.frequency_hz, s.notch2.frequency_hz, s.sensor_lowpass.cutoff_hz
    )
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

/// Apply changed parameters `np` (previous `p`) live: gains, servo filters (rebuilt only if
/// changed), motion limits; the new margin on /diagnostics.
fn retune(
    sh: &Shell,
    t: f64,
    ctrl: &mut TaskController,
    m: &mut Motion,
    lim: &PlanarLimits,
    p: &ControllerParams,
    np: &ControllerParams,
) -> Result<(), NodeError> {
    ctrl.set_gains(gains(np));
    if np.servo != p.servo {
        // Rebuilt filters preset on their first sample: no bump.
        ctrl.set_filters(np.servo_filters().map_err(core_err)?)
            .map_err(|e| NodeError::Core(e.to_string()))?;
        sh.diagnose(
            t,
            DiagnosticStatus::OK,
            &format!("servo filters now {}", servo_summary(np)),
            &[],
        );
    }
    m.retune(&motion_limits(np)).map_err(core_err)?;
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
fn period(m: &Motion, r: [f64; 3], y: [f64; 3], c: [f64; 3]) -> Period {
    Period {
        setpoint: [m.target[0], m.target[1], m.target[2]],
        reference: r,
        pose: y,
        error: [m.error[0], m.error[1], m.error[2]],
        command: c,
    }
}

/// A new accepted set-point re-arms a tripped loop, from home.
fn rearm_if_tripped(
    sh: &Shell,
    t: f64,
    p: &ControllerParams,
    dt: f64,
    ctrl: &mut TaskController,
    m: &mut Motion,
) -> Result<(), NodeError> {
    if m.guard.tripped().is_some() {
        m.guard.rearm();
        *ctrl = controller(p, dt)?;
        m.slew.reset(&[0.0; 3]);
        let why = "divergence guard re-armed by a new set-point";
        sh.diagnose(t, DiagnosticStatus::OK, why, &[]);
    }
    Ok(())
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
    let (mut sh, params) = Shell::start::<ControllerParams>(
        "controller",
        super::NAMESPACE,
        argv,
        |p| p.validate().map_err(|e| e.to_string()),
        stop,
    )?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let lim = limits::new(&p)?;
    let mut rec = recorder(&mut sh, &params, &lim, &p)?;
    let dt = 1.0 / p.rate_hz;
    let mut ctrl = controller(&p, dt)?;
    let sp_sub = sh.subscription::<PoseStamped>("setpoint", &setpoint_qos())?;
    let pose_sub = sh.subscription::<PoseStamped>("pose", &sensor_qos())?;
    let out = Outputs {
        cmd: sh.publisher::<TaskCommand>("task_command", &reliable_qos())?,
        status: sh.publisher::<DiagnosticArray>("on_target", &reliable_qos())?,
    };
    let mut m = Motion::new(&motion_limits(&p)).map_err(core_err)?;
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
            retune(&sh, t, &mut ctrl, &mut m, &lim, &p, &np)?;
            rec.retune(&mut sh, t, &np.recorder)?;
            (p, version) = (np, nv);
        }
        if setpoint_guard::take_all(
            &sp_sub,
            |raw| limits::setpoint(&lim, &p, raw).map(|v| v.to_vec()),
            &mut refusals,
            &mut m,
        ) {
            rearm_if_tripped(&sh, t, &p, dt, &mut ctrl, &mut m)?;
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
        let reference: [f64; 3] = {
            let r = m.slew.step(&m.target, dt);
            [r[0], r[1], r[2]]
        };
        let fresh = pose.filter(|_| since_pose < p.stale_periods);
        let cmd = if m.guard.tripped().is_some() {
            Some([0.0; 3])
        } else if p.mode == "semi_closed" {
            Some(reference)
        } else if let Some(y) = fresh {
            for i in 0..3 {
                m.error[i] = m.target[i] - y[i];
            }
            let track: Vec<f64> = (0..3).map(|i| reference[i] - y[i]).collect();
            if let Some(why) = m.guard.update(&track, PlanarLimits::outside(&p, y)) {
                sh.diagnose(t, DiagnosticStatus::ERROR, &format!("divergence guard tripped: {why}; safe state: home, PID reset; a new set-point re-arms"), &[]);
                ctrl = controller(&p, dt)?;
                Some([0.0; 3])
            } else {
                Some(PlanarLimits::clamp_command(&p, ctrl.update(reference, y)))
            }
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
        m.flags = match fresh {
            Some(_) if m.guard.tripped().is_none() => {
                m.on_target.update(&m.error, m.slew.arrived(&m.target), dt)
            }
            _ => m.on_target.update(&[f64::NAN; 3], false, dt),
        };
        if let Some(c) = cmd {
            last_cmd = c;
        }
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
