//! The peer-test harness: node processes killed on drop, one node set at a time, per-test DDS
//! domains, the rclpy peer scripts of tests/peer.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

/// One node set at a time: each set is 5–6 real-time processes, and on a 2-core machine two
/// sets side by side starve each other's 1.24 kHz loops (the watchdogs then fire, correctly).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// Children killed when the test ends, whatever happens.
pub struct Nodes(pub Vec<(String, Child)>);

impl Drop for Nodes {
    fn drop(&mut self) {
        for (_, c) in self.0.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Nodes {
    pub fn pid(&self, role: &str) -> u32 {
        self.0
            .iter()
            .find(|(n, _)| n == role)
            .map(|(_, c)| c.id())
            .expect("role started")
    }
}

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

pub fn python() -> PathBuf {
    let p = workspace().join(".venv/bin/python");
    assert!(
        p.exists(),
        "{} missing: run scripts/test.sh, which installs rclpy + Fast DDS into .venv",
        p.display()
    );
    p
}

/// A domain per test and process, so that parallel runs do not see each other.
pub fn domain(offset: u32) -> String {
    (10 + (std::process::id() * 7 + offset) % 200).to_string()
}

pub fn bin(name: &str) -> &'static str {
    match name {
        "stage_sim" => env!("CARGO_BIN_EXE_stage_sim"),
        "ppca_driver" => env!("CARGO_BIN_EXE_ppca_driver"),
        "vcm_driver" => env!("CARGO_BIN_EXE_vcm_driver"),
        "sensor_fusion" => env!("CARGO_BIN_EXE_sensor_fusion"),
        "kinematics" => env!("CARGO_BIN_EXE_kinematics"),
        "controller" => env!("CARGO_BIN_EXE_controller"),
        "trajectory" => env!("CARGO_BIN_EXE_trajectory"),
        "apa_driver" => env!("CARGO_BIN_EXE_apa_driver"),
        "hydraulic_valve_driver" => env!("CARGO_BIN_EXE_hydraulic_valve_driver"),
        "cnc_coarse_axis" => env!("CARGO_BIN_EXE_cnc_coarse_axis"),
        _ => unreachable!(),
    }
}

pub const PLANAR: [&str; 5] = [
    "stage_sim",
    "ppca_driver",
    "sensor_fusion",
    "kinematics",
    "controller",
];

/// The DFM node set (without the trajectory node).
pub const DFM: [&str; 5] = [
    "stage_sim",
    "vcm_driver",
    "sensor_fusion",
    "kinematics",
    "controller",
];

/// The tripod node set (without the trajectory node).
pub const TRIPOD: [&str; 5] = [
    "stage_sim",
    "apa_driver",
    "sensor_fusion",
    "kinematics",
    "controller",
];

/// The hexapod node set (without the trajectory node).
pub const HEXAPOD: [&str; 5] = [
    "stage_sim",
    "hydraulic_valve_driver",
    "sensor_fusion",
    "kinematics",
    "controller",
];

/// Start `roles` on domain `dom`, each with the arguments `args(role)`.
pub fn start(dom: &str, roles: &[&str], args: impl Fn(&str) -> Vec<String>) -> Nodes {
    let mut nodes = Nodes(Vec::new());
    for n in roles {
        let c = Command::new(bin(n))
            .args(args(n))
            .env("ROS_DOMAIN_ID", dom)
            .stdout(Stdio::null())
            .spawn()
            .expect("start node");
        nodes.0.push((n.to_string(), c));
    }
    nodes
}

/// The environment `source install/setup.bash` gives for the colcon-built flexstage_msgs
/// (built, or found up to date, by scripts/install_ros_interfaces.sh, once per test process).
pub fn interfaces_env() -> Vec<(&'static str, String)> {
    static BUILT: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    let built = BUILT.get_or_init(|| {
        let script = workspace().join("scripts/install_ros_interfaces.sh");
        let out = Command::new("bash").arg(&script).output();
        match out {
            Ok(o) if o.status.success() => Ok(()),
            Ok(o) => Err(format!(
                "{} failed:\n{}{}",
                script.display(),
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            )),
            Err(e) => Err(format!("{}: {e}", script.display())),
        }
    });
    if let Err(e) = built {
        panic!("{e}");
    }
    let pkg = workspace().join("target/colcon/install/flexstage_msgs");
    let join = |var: &str, dir: PathBuf| {
        let old = std::env::var(var).unwrap_or_default();
        let dir = dir.to_string_lossy().into_owned();
        if old.is_empty() {
            dir
        } else {
            format!("{dir}:{old}")
        }
    };
    vec![
        ("AMENT_PREFIX_PATH", join("AMENT_PREFIX_PATH", pkg.clone())),
        (
            "PYTHONPATH",
            join("PYTHONPATH", pkg.join("lib/python3.11/site-packages")),
        ),
        ("LD_LIBRARY_PATH", join("LD_LIBRARY_PATH", pkg.join("lib"))),
    ]
}

/// Run a peer script in tests/peer on domain `dom`; it must end with "peer: all checks passed".
pub fn peer(dom: &str, script: &str, env: &[(&str, String)]) {
    let mut cmd = Command::new(python());
    cmd.arg(workspace().join("tests/peer").join(script))
        .env("ROS_DOMAIN_ID", dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("run the rclpy peer");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success() && text.contains("peer: all checks passed"),
        "rclpy peer {script} failed:\n{text}"
    );
    // The peer's figures, shown with `cargo test -- --nocapture`.
    println!("{script}:\n{text}");
}

pub fn assert_alive(nodes: &mut Nodes, except: &str) {
    for (n, c) in nodes.0.iter_mut() {
        if n != except {
            assert!(
                c.try_wait().expect("status").is_none(),
                "node {n} died during the test"
            );
        }
    }
}

/// Arguments that put a role binary into `stage`'s node set.
pub fn stage_args(stage: &'static str) -> impl Fn(&str) -> Vec<String> {
    move |_| {
        vec![
            "--stage".into(),
            stage.into(),
            "--ros-args".into(),
            "-r".into(),
            format!("__ns:=/{stage}"),
        ]
    }
}

/// What the peer expects of `stage`'s graph with `roles` running, from the topic tables of
/// nodes/src/interface.rs: FLEXSTAGE_EXPECTED_NODES (the roles) and FLEXSTAGE_EXPECTED_TOPICS
/// (`name=type;…`, every topic a running role publishes or subscribes). /clock is left out:
/// it exists only under `publish_clock`, and ros2-client's own clock reader shows it typed
/// builtin_interfaces/msg/Time.
pub fn expected_graph(stage: &str, roles: &[&str]) -> Vec<(&'static str, String)> {
    use flexstage_nodes::interface::{self, EVERY_NODE};
    let table = interface::of(stage).expect("a stage with a node set");
    for r in roles {
        assert!(table.nodes.contains(r), "{r} is not a node of {stage}");
    }
    let topics: Vec<String> = table
        .topics
        .iter()
        .filter(|t| t.name != "/clock")
        .filter(|t| {
            t.publishers
                .iter()
                .chain(t.subscribers)
                .any(|n| *n == EVERY_NODE || roles.contains(n))
        })
        .map(|t| format!("{}={}", t.qualified(table.namespace), t.ty.ros_name()))
        .collect();
    vec![
        ("FLEXSTAGE_EXPECTED_NODES", roles.join(",")),
        ("FLEXSTAGE_EXPECTED_TOPICS", topics.join(";")),
    ]
}
