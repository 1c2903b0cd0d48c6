//! `discover --data <bag>` on a bag that carries the model's channels (issue 8: "--data <bag
//! dir | .mcap | .csv>"): a planar record with a hidden creep is written as a rosbag2/MCAP bag
//! with the topics and types the planar node suite publishes and the recorder records
//! (nodes/src/planar/mod.rs):
//!
//! | topic | type | what | → channel (analyse::series) |
//! |---|---|---|---|
//! | `/planar_3dof/actuator_command` | flexstage_msgs/ActuatorCommand | PPCA set-points [m] (`kinematics` → `ppca_driver`) | `cmd:ppca_1..3` [m] |
//! | `/planar_3dof/sensors` | flexstage_msgs/SensorReadings | the three capacitive probes [m] (`stage_sim`) | `meas:probe_1..3` [m] |
//! | `/planar_3dof/joint_states` | sensor_msgs/JointState | PPCA ports at 1/10 rate (`stage_sim`) | `meas:ppca_1..3` [m, from the provenance URDF] (not a model channel) |
//!
//! and `discover --stage planar_3dof` must name the creep, its actuator, recover the total
//! creep gain within 10 % and remove ≥ 90 % of the held-out excess over the noise floor.
//!
//! Release only (`cargo test --release --test discovery_bag`).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use flexstage_core::discovery::eval::{generate, score};
use flexstage_core::discovery::nominal::StageFiles;
use flexstage_core::discovery::report::DiscoveryReport;
use flexstage_core::timeseries::{ChannelKind, TimeSeries};
use flexstage_msgs::{ActuatorCommand, Header, JointState, SensorReadings, Time};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{BagWriter, WriterOptions};

const PLANAR_URDF: &str = include_str!("../urdf/planar_3dof.urdf");
const PLANAR_PARAMS: &str = include_str!("../params/planar_3dof.yaml");

fn files() -> StageFiles<'static> {
    StageFiles {
        planar_urdf: PLANAR_URDF,
        planar_params: PLANAR_PARAMS,
        tripod_urdf: include_str!("../urdf/tripod_3axis.urdf"),
        dfm_urdf: include_str!("../urdf/dfm_1dof.urdf"),
        dfm_params: include_str!("../params/dfm_1dof.yaml"),
    }
}

fn header(t: f64) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: "base".into(),
    }
}

/// (names, per-sample values) of the channels of `kind` in `ts`.
fn columns(ts: &TimeSeries, kind: ChannelKind) -> (Vec<String>, Vec<&[f64]>) {
    ts.of_kind(kind)
        .map(|c| (c.name.clone(), c.values.as_slice()))
        .unzip()
}

/// Write `ts` as the planar node suite's bag at `dir` (log time = header stamp, as the
/// recorder under sim time).
fn write_planar_bag(ts: &TimeSeries, dir: &std::path::Path) {
    let (cmd_names, cmd) = columns(ts, ChannelKind::Command);
    let (meas_names, meas) = columns(ts, ChannelKind::Measurement);
    assert_eq!(cmd_names, ["ppca_1", "ppca_2", "ppca_3"]);
    assert_eq!(meas_names, ["probe_1", "probe_2", "probe_3"]);
    let provenance = BTreeMap::from([
        ("urdf".to_string(), PLANAR_URDF.to_string()),
        ("stage".to_string(), "planar_3dof".to_string()),
    ]);
    let mut w = BagWriter::create(
        dir,
        WriterOptions {
            provenance,
            ..WriterOptions::default()
        },
    )
    .expect("bag");
    let ac = w
        .add_topic::<ActuatorCommand>("/planar_3dof/actuator_command", Reliability::Reliable, 10)
        .unwrap();
    let se = w
        .add_topic::<SensorReadings>("/planar_3dof/sensors", Reliability::BestEffort, 5)
        .unwrap();
    let js = w
        .add_topic::<JointState>("/planar_3dof/joint_states", Reliability::BestEffort, 5)
        .unwrap();
    for (i, &t) in ts.time.iter().enumerate() {
        let ns = (t * 1e9).round() as u64;
        let at = |v: &[&[f64]]| v.iter().map(|c| c[i]).collect::<Vec<f64>>();
        w.write(
            ac,
            ns,
            &ActuatorCommand {
                header: header(t),
                name: cmd_names.clone(),
                setpoint: at(&cmd),
            },
        )
        .unwrap();
        w.write(
            se,
            ns,
            &SensorReadings {
                header: header(t),
                name: meas_names.clone(),
                value: at(&meas),
            },
        )
        .unwrap();
        if i % 10 == 0 {
            w.write(
                js,
                ns,
                &JointState {
                    header: header(t),
                    name: cmd_names.clone(),
                    position: at(&cmd),
                    ..Default::default()
                },
            )
            .unwrap();
        }
    }
    w.finish().expect("bag closes");
}

#[test]
fn discover_finds_a_hidden_creep_in_a_planar_node_suite_bag() {
    let g = generate(&files(), "planar_3dof", &["creep"], 4242).expect("generate");
    let root = std::env::temp_dir().join(format!("flexstage_discover_bag_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let bag = root.join("creep_bag");
    write_planar_bag(&g.ts, &bag);
    // The bag converts back to the model's channels: same values, SI units, same times (the
    // span is cut to the last joint state, every channel covers it).
    let back = flexstage_analyse::bag_to_series(&flexstage_rosbag::read_bag(&bag).expect("reads"))
        .expect("converts");
    let n = back.series.len();
    assert!(
        n >= g.ts.len() - 10 && n <= g.ts.len(),
        "{n} samples of {}",
        g.ts.len()
    );
    for (a, b) in back.series.time.iter().zip(&g.ts.time) {
        assert!((a - b).abs() < 1e-9, "time {a} vs {b}");
    }
    for c in &g.ts.channels {
        let d = back
            .series
            .get(c.kind, &c.name)
            .unwrap_or_else(|| panic!("bag lost {}", c.key()));
        assert_eq!(d.unit, c.unit, "{}", c.key());
        assert_eq!(d.values[..], c.values[..n], "{}", c.key());
    }
    let json: PathBuf = root.join("discovery.json");
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["discover", "--stage", "planar_3dof", "--data"])
        .arg(&bag)
        .arg("--json")
        .arg(&json)
        .output()
        .expect("flexstage runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "discover on the bag: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}{stderr}");
    let report: DiscoveryReport =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parses");
    let r = score(&g, report);
    assert!(
        r.correct,
        "hidden {:?}, found {:?}: {stdout}",
        r.truth, r.found
    );
    let err = r.param_rel_err.expect("creep_gain_total compared");
    assert!(err <= 0.10, "creep_gain_total off by {:.1} %", 100.0 * err);
    assert!(
        r.excess_reduction >= 0.90,
        "held-out excess reduced by {:.3}",
        r.excess_reduction
    );
    eprintln!(
        "bag: hidden {:?} found {:?}; creep_gain_total error {:.2} %; excess reduction {:.3}; rms reduction {:.3}",
        r.truth,
        r.found,
        100.0 * err,
        r.excess_reduction,
        r.rms_reduction
    );
    let _ = std::fs::remove_dir_all(&root);
}
