//! Process mode, per stage: SIGKILL the driver's upstream node (the controller) and measure the
//! safe state where it acts, on the driver's published output (what stage_sim takes in): the
//! launcher keeps the other nodes running, the driver holds its last output for `hold_s`, then
//! ramps it to zero over `ramp_s` (the DFM's coil current goes to zero at once). The stamps of
//! the driver's and stage_sim's messages are ROS time: the system clock, one clock for both.

use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use flexstage_msgs::{ActuatorState, PoseStamped, SensorReadings};
use flexstage_nodes::shell::{reliable_qos, sensor_qos, Shell};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
struct NoParams {}

/// One node set at a time: the machine has 2 cores, and ROS_DOMAIN_ID is process-wide.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

struct Launcher(Child);

impl Drop for Launcher {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

fn children(launcher: u32, role: &str) -> Vec<u32> {
    let out = Command::new("pgrep")
        .args([
            "-P",
            &launcher.to_string(),
            "-f",
            &format!("node {role} --stage"),
        ])
        .output()
        .expect("pgrep");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect()
}

struct Case {
    stage: &'static str,
    driver: &'static str,
    /// Hold and ramp [s]; None: the driver zeroes its drive at once.
    hold_ramp: Option<(f64, f64)>,
    /// Trip time of the watchdog [s] (watchdog_periods / rate_hz).
    trip_s: f64,
    /// Set-point (x, z) [m] that loads the actuators before the kill.
    setpoint: (f64, f64),
}

fn kill_upstream_and_measure(c: Case, domain: u32) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    std::env::set_var("ROS_DOMAIN_ID", domain.to_string());
    let mut args = vec![
        "launch".to_string(),
        c.stage.into(),
        "--".into(),
        "--ros-args".into(),
    ];
    if let Some((h, r)) = c.hold_ramp {
        // Per-node parameters: only the driver has (and gets) these.
        for (k, v) in [("hold_s", h), ("ramp_s", r)] {
            args.extend(["-p".into(), format!("{}:{k}:={v:?}", c.driver)]);
        }
    }
    let mut l = Launcher(
        Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let stop = Arc::new(AtomicBool::new(false));
    let ns = format!("/{}", c.stage);
    let (mut sh, _) =
        Shell::start::<NoParams>("safe_state_probe", &ns, &[], |_| Ok(()), stop).unwrap();
    let state = sh
        .subscription::<ActuatorState>("actuator_state", &sensor_qos())
        .unwrap();
    let sensors = sh
        .subscription::<SensorReadings>("sensors", &sensor_qos())
        .unwrap();
    let sp = sh
        .publisher::<PoseStamped>("setpoint", &reliable_qos())
        .unwrap();
    // Up: the driver active (200 states in a row without SAFE_STATE).
    let t_up = Instant::now();
    let mut ok_run = 0;
    while ok_run < 200 {
        assert!(
            t_up.elapsed() < Duration::from_secs(90),
            "{}: never active",
            c.stage
        );
        while let Ok(Some((m, _))) = state.take() {
            let safe = m.status.contains(&ActuatorState::SAFE_STATE);
            ok_run = if safe { 0 } else { ok_run + 1 };
        }
        let _ = sensors.take();
        std::thread::sleep(Duration::from_millis(2));
    }
    let mut goal = PoseStamped::default();
    (goal.pose.position.x, goal.pose.position.z) = c.setpoint;
    goal.pose.orientation.w = 1.0;
    let _ = sp.publish(goal);
    // Settle 2 s; the stamps of the driver's and stage_sim's messages against the system
    // clock at receipt (samples queued before this window left out).
    let mut before: Option<ActuatorState> = None;
    let mut worst_stamp_s: f64 = 0.0;
    let t_sp = Instant::now();
    while t_sp.elapsed() < Duration::from_secs(2) {
        while let Ok(Some((m, _))) = state.take() {
            worst_stamp_s = worst_stamp_s.max((m.header.stamp.as_secs() - wall_s()).abs());
            before = Some(m);
        }
        while let Ok(Some((m, _))) = sensors.take() {
            worst_stamp_s = worst_stamp_s.max((m.header.stamp.as_secs() - wall_s()).abs());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(
        worst_stamp_s < 0.5,
        "{}: stamps {worst_stamp_s} s off the system clock",
        c.stage
    );
    let before = before.unwrap();
    let ctl = children(l.0.id(), "controller");
    assert_eq!(ctl.len(), 1, "{}: controller process {ctl:?}", c.stage);
    Command::new("kill")
        .args(["-KILL", &ctl[0].to_string()])
        .status()
        .unwrap();
    let t_kill = Instant::now();
    let (hold, ramp) = c.hold_ramp.unwrap_or((0.0, 0.0));
    let span = c.trip_s + hold + ramp + 0.8;
    let mut trace: Vec<(f64, bool, Vec<f64>)> = Vec::new();
    while t_kill.elapsed().as_secs_f64() < span {
        while let Ok(Some((m, _))) = state.take() {
            let safe = m.status.iter().all(|s| *s == ActuatorState::SAFE_STATE);
            trace.push((t_kill.elapsed().as_secs_f64(), safe, m.drive));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let t_safe = trace
        .iter()
        .find(|(_, s, _)| *s)
        .map(|(t, _, _)| *t)
        .unwrap_or_else(|| panic!("{}: no SAFE_STATE after the kill", c.stage));
    assert!(
        t_safe < c.trip_s + 0.25,
        "{}: safe state at +{t_safe} s",
        c.stage
    );
    let scale = before.drive.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(
        scale > 0.0,
        "{}: drive {:?} before the kill",
        c.stage,
        before.drive
    );
    if let Some((hold, ramp)) = c.hold_ramp {
        // Held: within 2 % of the last drive before the kill until the hold ends.
        for (t, safe, d) in trace
            .iter()
            .filter(|(t, ..)| *t > t_safe + 0.02 && *t < t_safe + hold - 0.05)
        {
            assert!(*safe, "{}: left the safe state at +{t}", c.stage);
            for (a, b) in d.iter().zip(&before.drive) {
                assert!(
                    (a - b).abs() <= 0.02 * scale,
                    "{}: +{t} s drive {d:?} vs held {:?}",
                    c.stage,
                    before.drive
                );
            }
        }
        // Ramping: strictly between held and zero half-way down the ramp.
        let mid = trace
            .iter()
            .find(|(t, ..)| *t > t_safe + hold + 0.5 * ramp)
            .expect("samples in the ramp");
        let m = mid.2.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(
            m > 0.2 * scale && m < 0.8 * scale,
            "{}: mid-ramp drive {m} of {scale}",
            c.stage
        );
    }
    // Zero at the end.
    let last = trace.last().unwrap();
    assert!(
        last.1 && last.2.iter().all(|v| v.abs() <= 0.02 * scale),
        "{}: drive {:?} at +{} s",
        c.stage,
        last.2,
        last.0
    );
    // The launcher and the other nodes kept running.
    assert!(
        l.0.try_wait().unwrap().is_none(),
        "{}: launcher ended",
        c.stage
    );
    for role in ["stage_sim", c.driver, "sensor_fusion"] {
        assert_eq!(
            children(l.0.id(), role).len(),
            1,
            "{}: {role} stopped",
            c.stage
        );
    }
    Command::new("kill")
        .args(["-INT", &l.0.id().to_string()])
        .status()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(15);
    while l.0.try_wait().unwrap().is_none() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut err = String::new();
    use std::io::Read;
    l.0.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(
        err.contains("node controller exited") && err.contains("keep running"),
        "{}: launcher did not report the exit: {err}",
        c.stage
    );
}

fn domain(offset: u32) -> u32 {
    30 + (std::process::id() * 13 + offset) % 180
}

#[test]
fn planar_driver_holds_then_ramps_when_its_controller_is_killed() {
    kill_upstream_and_measure(
        Case {
            stage: "planar_3dof",
            driver: "ppca_driver",
            hold_ramp: Some((0.4, 0.6)),
            trip_s: 25.0 / 1240.0,
            setpoint: (10e-6, 0.0),
        },
        domain(1),
    );
}

#[test]
fn tripod_driver_holds_then_ramps_when_its_controller_is_killed() {
    kill_upstream_and_measure(
        Case {
            stage: "tripod_3axis",
            driver: "apa_driver",
            hold_ramp: Some((0.4, 0.6)),
            trip_s: 20.0 / 1000.0,
            setpoint: (0.0, 5e-6),
        },
        domain(2),
    );
}

#[test]
fn hexapod_driver_holds_then_ramps_when_its_controller_is_killed() {
    kill_upstream_and_measure(
        Case {
            stage: "hexapod_6dof",
            driver: "hydraulic_valve_driver",
            hold_ramp: Some((0.4, 0.6)),
            trip_s: 20.0 / 1000.0,
            setpoint: (1e-6, 3e-6),
        },
        domain(3),
    );
}

#[test]
fn dfm_driver_zeroes_its_coil_when_its_controller_is_killed() {
    kill_upstream_and_measure(
        Case {
            stage: "dfm_1dof",
            driver: "vcm_driver",
            hold_ramp: None,
            trip_s: 20.0 / 2000.0,
            setpoint: (1e-3, 0.0),
        },
        domain(4),
    );
}
