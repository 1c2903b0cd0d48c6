//! The fuzz targets: every parser of outside input, each seeded with the repository's real
//! files (bags, params/*.yaml, urdf/*.urdf) or messages taken from the reference bags.

use std::path::PathBuf;
use std::sync::OnceLock;

use flexstage_msgs::{Header, JointState, PoseStamped, Time};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{read_bag, read_mcap_bytes, BagWriter, Compression, Split, WriterOptions};

use super::engine::Target;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &str, ext: &str) -> Vec<Vec<u8>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(workspace().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// A scratch directory of this process (in memory where /dev/shm exists: a file rewritten per
/// execution is slow on a disk that discards on truncate).
fn scratch(name: &str) -> PathBuf {
    let shm = PathBuf::from("/dev/shm");
    let base = if shm.is_dir() {
        shm
    } else {
        std::env::temp_dir()
    };
    let d = base.join(format!("flexstage-fuzz-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Small bags by our writer (each compression, a split pair), as file bytes.
fn small_bags() -> &'static Vec<Vec<u8>> {
    static BAGS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    BAGS.get_or_init(|| {
        let root = scratch("seeds");
        let mut out = Vec::new();
        for (i, c) in [Compression::Zstd, Compression::Lz4, Compression::None]
            .iter()
            .enumerate()
        {
            let dir = root.join(format!("b{i}"));
            let _ = std::fs::remove_dir_all(&dir);
            let opts = WriterOptions {
                chunk_size: 1024,
                compress: *c != Compression::None,
                lz4: *c == Compression::Lz4,
                split: Split {
                    max_bytes: (i == 0).then_some(3000),
                    max_duration_ns: None,
                },
                ..Default::default()
            };
            let mut w = BagWriter::create(&dir, opts).unwrap();
            let p = w
                .add_topic::<PoseStamped>("/s/pose", Reliability::BestEffort, 5)
                .unwrap();
            let j = w
                .add_topic::<JointState>("/s/joint_states", Reliability::Reliable, 5)
                .unwrap();
            for k in 0..40u64 {
                let header = Header {
                    stamp: Time::from_secs(k as f64 * 1e-3),
                    frame_id: "home".into(),
                };
                let mut pose = PoseStamped {
                    header: header.clone(),
                    ..Default::default()
                };
                pose.pose.position.x = k as f64 * 1e-6;
                w.write(p, k * 1_000_000, &pose).unwrap();
                let js = JointState {
                    header,
                    name: vec!["a".into()],
                    position: vec![k as f64],
                    ..Default::default()
                };
                w.write(j, k * 1_000_000, &js).unwrap();
            }
            let dir = w.finish().unwrap();
            let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .collect();
            names.sort();
            out.extend(names.iter().map(|p| std::fs::read(p).unwrap()));
        }
        // The reference bag's start: header, provenance, first chunks, cut (no footer).
        let r = std::fs::read(
            workspace().join("bags/planar_circle_8um_s_closed/planar_circle_8um_s_closed_0.mcap"),
        )
        .unwrap();
        out.push(r[..40_000.min(r.len())].to_vec());
        out
    })
}

fn bag_class(r: Result<flexstage_rosbag::Bag, flexstage_rosbag::ReadError>) -> String {
    match r {
        Ok(b) => format!(
            "ok {} {}",
            b.topics.len(),
            b.warnings
                .iter()
                .map(|w| w.split(':').nth(1).unwrap_or("").len().min(9).to_string())
                .collect::<Vec<_>>()
                .join(",")
        ),
        Err(e) => format!(
            "err {}",
            e.to_string()
                .chars()
                .filter(|c| c.is_alphabetic())
                .take(40)
                .collect::<String>()
        ),
    }
}

fn run_mcap(b: &[u8]) -> String {
    bag_class(read_mcap_bytes(b, "fuzz.mcap"))
}

/// The reference bags' metadata.yaml, read with a small bag under the names they list.
fn run_metadata(b: &[u8]) -> String {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let d = scratch("meta");
        for n in [
            "planar_circle_8um_s_closed_0.mcap",
            "planar_circle_8um_s_semi_closed_0.mcap",
        ] {
            std::fs::write(d.join(n), &small_bags()[1]).unwrap();
        }
        d
    });
    std::fs::write(dir.join("metadata.yaml"), b).unwrap();
    bag_class(read_bag(dir))
}

fn metadata_seeds() -> Vec<Vec<u8>> {
    [
        "planar_circle_8um_s_closed",
        "planar_circle_8um_s_semi_closed",
    ]
    .iter()
    .map(|b| std::fs::read(workspace().join("bags").join(b).join("metadata.yaml")).unwrap())
    .collect()
}

const TYPES: [&str; 8] = [
    "geometry_msgs/msg/PoseStamped",
    "sensor_msgs/msg/JointState",
    "diagnostic_msgs/msg/DiagnosticArray",
    "rosgraph_msgs/msg/Clock",
    "flexstage_msgs/msg/ActuatorCommand",
    "flexstage_msgs/msg/ActuatorState",
    "flexstage_msgs/msg/SensorReadings",
    "flexstage_msgs/msg/TaskCommand",
];

/// First byte: the type; the rest: the CDR payload.
fn run_cdr(b: &[u8]) -> String {
    let Some((&t, payload)) = b.split_first() else {
        return "empty".into();
    };
    let ty = TYPES[t as usize % TYPES.len()];
    match flexstage_rosbag::decode::decode(ty, payload) {
        Ok(Some(m)) => format!("ok {t} {}", m.stamp_s().is_some()),
        Ok(None) => "unknown".into(),
        Err(e) => format!("err {}", e.chars().take(12).collect::<String>()),
    }
}

/// One message of each type in the reference bags, re-encoded (as recorded), plus the rest.
fn cdr_seeds() -> Vec<Vec<u8>> {
    use flexstage_rosbag::Decoded;
    fn enc<M: serde::Serialize>(t: usize, m: &M) -> Vec<u8> {
        let mut v = vec![t as u8, 0, 1, 0, 0];
        v.extend(cdr_encoding::to_vec::<M, byteorder::LittleEndian>(m).unwrap());
        v
    }
    let mut out = Vec::new();
    for bag in [
        "planar_circle_8um_s_closed",
        "planar_circle_8um_s_semi_closed",
    ] {
        let b = read_bag(&workspace().join("bags").join(bag)).unwrap();
        let mut seen = std::collections::BTreeSet::new();
        for m in &b.messages {
            let t = TYPES
                .iter()
                .position(|t| *t == b.topics[m.topic].type_name)
                .unwrap_or(0);
            if !seen.insert(t) {
                continue;
            }
            out.push(match &m.msg {
                Decoded::Pose(x) => enc(t, x),
                Decoded::JointState(x) => enc(t, x),
                Decoded::Diagnostics(x) => enc(t, x),
                Decoded::Clock(x) => enc(t, x),
                Decoded::ActuatorCommand(x) => enc(t, x),
                Decoded::ActuatorState(x) => enc(t, x),
                Decoded::SensorReadings(x) => enc(t, x),
                Decoded::TaskCommand(x) => enc(t, x),
            });
        }
    }
    out.push(enc(3, &flexstage_msgs::Clock::default()));
    out.push(enc(4, &flexstage_msgs::ActuatorCommand::default()));
    out.push(enc(7, &flexstage_msgs::TaskCommand::default()));
    out
}

/// NUL-separated arguments; parsed, then loaded as the recorder's parameters (the `-p`
/// values are YAML).
fn run_ros_args(b: &[u8]) -> String {
    let text = String::from_utf8_lossy(b);
    let args: Vec<&str> = text.split('\0').collect();
    match flexstage_nodes::ros_args::parse(&args) {
        Ok(mut a) => {
            // Files named on a fuzzed command line are not opened.
            a.params_files.clear();
            let _ = a.resolve("/planar_3dof", "recorder", "~/x");
            let r = flexstage_nodes::params::LiveParams::<flexstage_nodes::recorder::RecorderParams>::load("recorder", "/planar_3dof", &a, |_| Ok(()));
            format!("ok {} {}", a.params.len(), r.is_ok())
        }
        Err(e) => format!("err {}", e.to_string().chars().take(10).collect::<String>()),
    }
}

fn ros_args_seeds() -> Vec<Vec<u8>> {
    [
        "--ros-args\0-r\0__ns:=/planar_3dof\0-p\0output:='bag'\0-p\0topics:=['setpoint', 'pose']\0-p\0split_max_bytes:=86016\0--\0x",
        "--ros-args\0-r\0__node:=rec\0-r\0pose:=/other/pose\0--log-level\0debug\0-p\0chunk_size_bytes:=4096\0-p\0flush_interval_s:=0.2",
        "a\0--ros-args\0-p\0compression:=lz4\0-p\0seed:=7\0--params-file\0params/planar_3dof.yaml\0--\0b",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// A params file through every stage's loader.
fn run_params(b: &[u8]) -> String {
    use flexstage_core::stages::{
        dfm_1dof::DfmParams, hexapod_6dof::params::HexapodParams, planar_3dof::setup,
        tripod_3axis::TripodParams,
    };
    let t = String::from_utf8_lossy(b);
    let s = "fuzz.yaml";
    let planar = flexstage_core::params::node_params::<setup::StageSimParams>(
        &t,
        s,
        "stage_sim",
        "/planar_3dof",
    )
    .is_ok();
    let ctl = flexstage_core::params::node_params::<setup::ControllerParams>(
        &t,
        s,
        "controller",
        "/planar_3dof",
    )
    .is_ok();
    let r = [
        DfmParams::load(&t, s).is_ok(),
        HexapodParams::load(&t, s).is_ok(),
        TripodParams::load(&t, s).is_ok(),
        planar,
        ctl,
    ];
    format!("{r:?}")
}

/// A URDF with its flexure/beam extension elements, and every accessor on what it gives.
fn run_urdf(b: &[u8]) -> String {
    let t = String::from_utf8_lossy(b);
    match flexstage_core::urdf::StageUrdf::parse(&t, "fuzz.urdf") {
        Ok(u) => {
            for j in u.movable_joint_names() {
                let _ = u.joint(&j);
                let _ = u.flexure(&j).map(|f| f.get("stiffness"));
                let _ = u.beam(&j).map(|f| f.get("length"));
                let _ = u.inertia(&j);
            }
            format!("ok {} {}", u.joints.len(), u.flexures.len())
        }
        Err(e) => format!(
            "err {}",
            e.to_string()
                .chars()
                .filter(|c| c.is_alphabetic())
                .take(24)
                .collect::<String>()
        ),
    }
}

/// Report-only targets (core/src/discovery/ is owned elsewhere): CSV time series and replay
/// model files.
fn run_discovery_csv(b: &[u8]) -> String {
    match flexstage_core::discovery::csv::parse(&String::from_utf8_lossy(b), "fuzz.csv") {
        Ok(ts) => format!("ok {}", ts.len().min(3)),
        Err(e) => format!(
            "err {}",
            e.to_string()
                .chars()
                .filter(|c| c.is_alphabetic())
                .take(24)
                .collect::<String>()
        ),
    }
}

fn csv_seeds() -> Vec<Vec<u8>> {
    vec![b"t,meas:x[m],cmd:x[m]\n0,0,0\n0.001,1e-6,2e-6\n0.002,2e-6,2e-6\n".to_vec()]
}

const YAML_TOKENS: &[&str] = &[
    "&a ",
    "*a",
    "[",
    "]",
    "{",
    "}",
    "- ",
    ": ",
    "~",
    "!!binary ",
    "1e309",
    "-.inf",
    ".nan",
    "99999999999999999999",
    "\n",
    "  ",
    "'",
    "\"",
    "<<: *a",
    "..",
    "/",
    "\t",
    "? ",
    "0x",
    "-1",
];
const URDF_TOKENS: &[&str] = &[
    "<",
    ">",
    "</",
    "/>",
    "<flexure ",
    "<beam ",
    "<joint ",
    "name=\"",
    "\"",
    "&amp;",
    "&#0;",
    "<!DOCTYPE x [<!ENTITY e \"ee\">]>",
    "&e;",
    "1e400",
    "nan",
    "-",
    "0",
    "inf",
    "xyz=\"",
    "rpy=\"",
    " ",
];
const ARG_TOKENS: &[&str] = &[
    "\0",
    "--ros-args",
    "-r",
    "-p",
    "--params-file",
    "--log-level",
    "--",
    ":=",
    "__ns",
    "__node",
    "~",
    "/",
    "[",
    "]",
    "{",
    "}",
    "'",
    "1e309",
    ".nan",
    "&a",
    "*a",
];

/// Every target; `report_only` ones are in code owned elsewhere (findings reported, not fixed).
pub fn targets() -> Vec<(Target, bool)> {
    vec![
        (
            Target {
                name: "mcap",
                seeds: || small_bags().clone(),
                tokens: &["\u{6}", "\u{7}", "zstd", "lz4", "ros2"],
                run: run_mcap,
            },
            false,
        ),
        (
            Target {
                name: "metadata",
                seeds: metadata_seeds,
                tokens: YAML_TOKENS,
                run: run_metadata,
            },
            false,
        ),
        (
            Target {
                name: "cdr",
                seeds: cdr_seeds,
                tokens: &[],
                run: run_cdr,
            },
            false,
        ),
        (
            Target {
                name: "ros_args",
                seeds: ros_args_seeds,
                tokens: ARG_TOKENS,
                run: run_ros_args,
            },
            false,
        ),
        (
            Target {
                name: "params",
                seeds: || files("params", "yaml"),
                tokens: YAML_TOKENS,
                run: run_params,
            },
            false,
        ),
        (
            Target {
                name: "urdf",
                seeds: || files("urdf", "urdf"),
                tokens: URDF_TOKENS,
                run: run_urdf,
            },
            false,
        ),
        (
            Target {
                name: "discovery_csv",
                seeds: csv_seeds,
                tokens: &[",", "\n", "[", "]", ":", "nan", "1e309", "-"],
                run: run_discovery_csv,
            },
            true,
        ),
    ]
}
