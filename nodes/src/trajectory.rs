//! `trajectory`: the paper trajectories (hold, circle, sine scan, tanh pyramid, ellipse) as
//! set-points on `setpoint`, generic over the stage's task axes. Start and stop at run time
//! with the `enabled` parameter (`ros2 param set /<stage>/trajectory enabled true`); a program
//! change takes effect at the next start. Publishes "finished" on /diagnostics at the end.
//! The wave generator (`wave.*`, `core::wave`; docs/servo.md) is started and stopped the same
//! way with `wave_enabled`, or by the services `~/wave/start` and `~/wave/stop`
//! (std_srvs/Trigger); its trigger events (cycle starts, chosen points, end) go out on
//! `wave_trigger`, stamped like the set-point of their tick.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::trajectory::program::{Program, ProgramParams};
use flexstage_core::wave::params::WaveParams;
use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, PoseStamped};
use serde::{Deserialize, Serialize};

use crate::pose_axes::{parse_axes, to_pose};
use crate::shell::{header, reliable_qos, setpoint_qos, Rate, Shell};
use crate::trigger_service;
use crate::wave_player::{trigger_msg, WavePlayer};
use crate::NodeError;

/// Parameters of the trajectory node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    /// Running (live start/stop).
    pub enabled: bool,
    /// Restart at the end.
    pub repeat: bool,
    /// Publication rate [Hz].
    pub rate_hz: f64,
    /// Pose components of the stage's task axes, in order (e.g. [x, y, yaw]).
    pub axes: Vec<String>,
    /// Frame of the set-points.
    pub frame_id: String,
    /// The program.
    pub program: ProgramParams,
    /// Playing the wave generator (live start/stop; not together with `enabled`).
    pub wave_enabled: bool,
    /// The wave generator's table and playback.
    pub wave: WaveParams,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        TrajectoryParams {
            enabled: false,
            repeat: false,
            rate_hz: 1240.0,
            axes: vec!["x".into(), "y".into(), "yaw".into()],
            frame_id: "home".into(),
            program: ProgramParams::default(),
            wave_enabled: false,
            wave: WaveParams::default(),
        }
    }
}

fn validate(p: &TrajectoryParams) -> Result<(), String> {
    if !(p.rate_hz > 0.0 && p.rate_hz <= 20_000.0) {
        return Err(format!("rate_hz = {} must be in (0, 20000]", p.rate_hz));
    }
    let axes = parse_axes(&p.axes)?;
    if p.enabled && p.wave_enabled {
        return Err("enabled and wave_enabled: one set-point source at a time".into());
    }
    WavePlayer::new(&p.wave, p.rate_hz, axes.len()).map_err(|e| format!("wave: {e}"))?;
    Program::new(&p.program, axes.len())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Run the node in `ns` with the stage's default task axes (e.g. `[x]`) and, if given, rate
/// [Hz], unless the arguments set `axes` themselves.
pub fn run_with_defaults(
    ns: &str,
    argv: &[String],
    stop: Arc<AtomicBool>,
    axes: &str,
    rate_hz: Option<f64>,
) -> Result<(), NodeError> {
    let mut args = argv.to_vec();
    if !args.iter().any(|a| a.starts_with("axes:=")) {
        args.extend(["--ros-args".into(), "-p".into(), format!("axes:={axes}")]);
        if let Some(r) = rate_hz {
            args.extend(["-p".into(), format!("rate_hz:={r:?}")]);
        }
    }
    run_in(ns, &args, stop)
}

/// Answer `~/wave/start` and `~/wave/stop` (std_srvs/Trigger) by setting `wave_enabled`
/// through the node's parameters, so the same rules apply (refused while a program runs) and
/// parameter clients see the change; the wave starts or stops on the next tick.
fn serve_wave_services(
    sh: &Shell,
    now: f64,
    start: &trigger_service::TriggerServer,
    stop: &trigger_service::TriggerServer,
    playing: bool,
) {
    let set = |on: bool| {
        sh.node
            .set_parameter("wave_enabled", ros2_client::ParameterValue::Boolean(on))
            .map(|_| format!("wave_enabled = {on}"))
    };
    let served = [
        trigger_service::serve(start, || {
            if playing {
                Err("a wave is already playing".into())
            } else {
                set(true)
            }
        }),
        trigger_service::serve(stop, || {
            if playing {
                set(false)
            } else {
                Err("no wave is playing".into())
            }
        }),
    ];
    for e in served.into_iter().filter_map(Result::err) {
        sh.diagnose(
            now,
            DiagnosticStatus::WARN,
            &format!("wave service: {e}"),
            &[],
        );
    }
}

/// A parameter the node resets itself at a program's end: a refusal means parameter clients
/// still read `true` while nothing plays, so it is reported.
fn reset_reported(sh: &Shell, now: f64, name: &str, r: Result<(), String>) {
    if let Err(e) = r {
        let what = format!("{name} not reset to false at the end: {e}");
        sh.diagnose(now, DiagnosticStatus::WARN, &what, &[]);
    }
}

/// Run until `stop`; `default_ns` is the stage namespace.
pub fn run_in(default_ns: &str, argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<TrajectoryParams>("trajectory", default_ns, argv, validate, stop)?;
    let sp_pub = sh.publisher::<PoseStamped>("setpoint", &setpoint_qos())?;
    let trig_pub = sh.publisher::<DiagnosticArray>("wave_trigger", &reliable_qos())?;
    let wave_start = trigger_service::server(&mut sh, "wave/start")?;
    let wave_stop = trigger_service::server(&mut sh, "wave/stop")?;
    let (mut p, mut version) = params.get();
    let mut rate = Rate::new(p.rate_hz);
    let mut running: Option<(Program, f64)> = None;
    let mut wave: Option<WavePlayer> = None;
    // The parameter version a wave finished in: not restarted until the parameters change
    // (its own wave_enabled = false is one).
    let mut wave_done: Option<u64> = None;
    while !sh.stopping() {
        let now = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            (p, version) = (np, nv);
        }
        serve_wave_services(&sh, now, &wave_start, &wave_stop, wave.is_some());
        let axes = parse_axes(&p.axes).map_err(NodeError::Core)?;
        if p.wave_enabled && wave.is_none() && wave_done != Some(version) {
            let w = WavePlayer::new(&p.wave, p.rate_hz, axes.len()).map_err(NodeError::Core)?;
            let what = format!("wave started ({:.3} s per cycle)", w.cycle_s());
            sh.diagnose(now, DiagnosticStatus::OK, &what, &[]);
            wave = Some(w);
        } else if !p.wave_enabled && wave.is_some() {
            wave = None;
            sh.diagnose(now, DiagnosticStatus::OK, "wave stopped", &[]);
        }
        if let Some(w) = &mut wave {
            let tick = w.next(axes.len());
            let stamp = header(now, &p.frame_id);
            sh.sent(sp_pub.publish(PoseStamped {
                header: stamp,
                pose: to_pose(&axes, &tick.setpoint),
            }));
            if !tick.events.is_empty() {
                let ns = sh.namespace.clone();
                sh.sent(trig_pub.publish(trigger_msg(&ns, now, &p.frame_id, &tick.events)));
            }
            if tick.finished {
                wave = None;
                wave_done = Some(version);
                sh.diagnose(now, DiagnosticStatus::OK, "wave finished", &[]);
                let reset = sh
                    .node
                    .set_parameter("wave_enabled", ros2_client::ParameterValue::Boolean(false));
                reset_reported(&sh, now, "wave_enabled", reset);
            }
        }
        // Under use_sim_time the clock reads 0 until the first /clock arrives: start then, or
        // the approach and dwell would be cut by the clock's jump.
        let clock_ready = !sh.use_sim_time() || now > 0.0;
        if p.enabled && running.is_none() && clock_ready {
            let prog = Program::new(&p.program, p.axes.len())?;
            sh.diagnose(
                now,
                DiagnosticStatus::OK,
                &format!("started {} ({:.3} s)", p.program.kind, prog.duration_s()),
                &[],
            );
            running = Some((prog, now));
        } else if !p.enabled && running.is_some() {
            running = None;
            sh.diagnose(now, DiagnosticStatus::OK, "stopped", &[]);
        }
        if let Some((prog, t0)) = &running {
            let t = now - t0;
            sh.sent(sp_pub.publish(PoseStamped {
                header: header(now, &p.frame_id),
                pose: to_pose(&axes, &prog.setpoint(t)),
            }));
            if t > prog.duration_s() {
                sh.diagnose(
                    now,
                    DiagnosticStatus::OK,
                    &format!("finished {}", p.program.kind),
                    &[],
                );
                if p.repeat {
                    running = Some((Program::new(&p.program, p.axes.len())?, now));
                } else {
                    running = None;
                    // Through the node, so the parameter services report it too.
                    let reset = sh
                        .node
                        .set_parameter("enabled", ros2_client::ParameterValue::Boolean(false));
                    reset_reported(&sh, now, "enabled", reset);
                }
            }
        }
        sh.tick(&mut rate);
    }
    Ok(())
}
