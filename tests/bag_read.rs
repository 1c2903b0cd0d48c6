//! Our bag reader against a writer nobody here wrote (Python `rosbags`), against our own writer
//! (split files, lz4, no compression), and on bad input: truncated, corrupted, unknown types,
//! empty, not MCAP — partial results with warnings or clear errors, never a panic.

use std::path::{Path, PathBuf};
use std::process::Command;

use flexstage_analyse::bag_to_series;
use flexstage_core::timeseries::ChannelKind;
use flexstage_msgs::{Header, JointState, Point, Pose, PoseStamped, Quaternion, Time};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{read_bag, BagWriter, Decoded, ReadError, Split, WriterOptions};

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-bagread-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bag_written_by_python_rosbags_reads_back_with_the_same_values() {
    let dir = scratch("rosbags");
    let bag_dir = dir.join("pybag");
    let out = Command::new(workspace().join(".venv/bin/python"))
        .arg(workspace().join("tests/peer/rosbags_write.py"))
        .arg(&bag_dir)
        .arg(workspace().join("msgs/msg"))
        .output()
        .expect("python rosbags (scripts/test.sh installs it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let written: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let bag = read_bag(&bag_dir).unwrap();
    for (topic, ty) in [
        ("/planar_3dof/pose", "geometry_msgs/msg/PoseStamped"),
        ("/planar_3dof/setpoint", "geometry_msgs/msg/PoseStamped"),
        ("/planar_3dof/joint_states", "sensor_msgs/msg/JointState"),
        (
            "/planar_3dof/actuator_state",
            "flexstage_msgs/msg/ActuatorState",
        ),
        ("/clock", "rosgraph_msgs/msg/Clock"),
        ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
    ] {
        let t = bag
            .topic(topic)
            .unwrap_or_else(|| panic!("{topic} missing"));
        assert_eq!(t.type_name, ty);
        assert_eq!(t.count, written[topic].as_u64().unwrap(), "{topic}");
        assert_eq!(t.skipped, 0, "{topic}");
    }
    // std_msgs/String is not ours: skipped, counted, one warning naming the topic.
    let chatter = bag.topic("/chatter").unwrap();
    assert_eq!((chatter.count, chatter.skipped), (0, 250));
    assert_eq!(
        bag.warnings
            .iter()
            .filter(|w| w.contains("/chatter"))
            .count(),
        1,
        "{:?}",
        bag.warnings
    );
    assert_eq!(bag.files.len(), 1);
    assert!(bag.files[0].complete);
    // Values: bit-identical doubles, the stamps and log times as written.
    let poses: Vec<&PoseStamped> = bag
        .messages
        .iter()
        .filter(|m| bag.topics[m.topic].name == "/planar_3dof/pose")
        .map(|m| match &m.msg {
            Decoded::Pose(p) => p,
            other => panic!("{other:?}"),
        })
        .collect();
    for k in [0usize, 137, 249] {
        let p = poses[k];
        assert_eq!(p.pose.position.x, 1e-6 * (k as f64 / 10.0).sin());
        assert_eq!(p.pose.position.y, 2e-6 * (k as f64 / 10.0).cos());
        assert!((p.pose.orientation.to_rpy()[2] - 1e-5 * k as f64).abs() < 1e-15);
        assert_eq!(p.header.frame_id, "planar_3dof_home");
        let ns = 1_500_000_000u64 + k as u64 * 2_000_000;
        assert_eq!(
            p.header.stamp,
            Time {
                sec: (ns / 1_000_000_000) as i32,
                nanosec: (ns % 1_000_000_000) as u32
            }
        );
    }
    let diag: Vec<_> = bag
        .messages
        .iter()
        .filter_map(|m| match &m.msg {
            Decoded::Diagnostics(d) => Some(d),
            _ => None,
        })
        .collect();
    assert_eq!(diag[2].status[0].message, "k=100");
    assert_eq!(diag[2].status[0].level, 1);
    assert_eq!(diag[2].status[0].values[0].value, "100");
    // The typed series: pose → meas:x/y/theta_z (z and the tilts are zero: left out), joint and
    // actuator channels, one time base (the pose's), cut to the span every channel covers.
    let s = bag_to_series(&bag).unwrap().series;
    assert!(s.get(ChannelKind::Measurement, "z").is_none());
    let th = s.get(ChannelKind::Command, "theta_z").unwrap();
    assert_eq!(th.unit, "rad");
    assert_eq!(s.len(), 249, "joint_states end at k = 248");
    assert!((s.time[10] - 0.020).abs() < 1e-12);
    let port = &s.get(ChannelKind::Measurement, "ppca_1").unwrap().values;
    // Odd k lie between two joint_states samples: linear interpolation is exact for a ramp.
    assert!((port[137] - 3e-8 * 137.0).abs() < 1e-20, "{}", port[137]);
    let sensor = &s
        .get(ChannelKind::Measurement, "ppca_1.sensor")
        .unwrap()
        .values;
    assert_eq!(sensor[200], 3.9e-8 * 200.0);
    let status = &s.get(ChannelKind::Aux, "ppca_1.status").unwrap().values;
    assert_eq!((status[7], status[8]), (1.0, 2.0));
    assert_eq!(s.get(ChannelKind::Aux, "ppca_1.drive").unwrap().unit, "V");
    let _ = std::fs::remove_dir_all(&dir);
}

fn pose(t: f64, x: f64) -> PoseStamped {
    PoseStamped {
        header: Header {
            stamp: Time::from_secs(t),
            frame_id: "home".into(),
        },
        pose: Pose {
            position: Point { x, y: -x, z: 0.0 },
            orientation: Quaternion::from_yaw(0.5 * x),
        },
    }
}

/// A bag of 4000 poses (and 400 joint states) by our writer, small chunks.
fn write_ours(dir: &Path, opts: WriterOptions) -> PathBuf {
    let bag = dir.join("ours");
    let mut w = BagWriter::create(&bag, opts).unwrap();
    let p = w
        .add_topic::<PoseStamped>("/s/pose", Reliability::BestEffort, 5)
        .unwrap();
    let j = w
        .add_topic::<JointState>("/s/joint_states", Reliability::BestEffort, 5)
        .unwrap();
    for k in 0..4000u64 {
        let t = k as f64 * 1e-3;
        w.write(p, k * 1_000_000, &pose(t, 1e-6 * k as f64))
            .unwrap();
        if k % 10 == 0 {
            let js = JointState {
                header: Header {
                    stamp: Time::from_secs(t),
                    frame_id: String::new(),
                },
                name: vec!["a".into()],
                position: vec![k as f64],
                ..Default::default()
            };
            w.write(j, k * 1_000_000, &js).unwrap();
        }
    }
    w.finish().unwrap()
}

#[test]
fn our_writer_round_trips_split_and_every_compression() {
    let dir = scratch("ours");
    for (i, (compress, lz4, split)) in [
        (true, false, None),
        (true, true, Some(40_000u64)),
        (false, false, Some(60_000u64)),
    ]
    .into_iter()
    .enumerate()
    {
        let sub = dir.join(i.to_string());
        std::fs::create_dir_all(&sub).unwrap();
        let opts = WriterOptions {
            chunk_size: 16 * 1024,
            compress,
            lz4,
            split: Split {
                max_bytes: split,
                max_duration_ns: None,
            },
            ..Default::default()
        };
        let bag = read_bag(&write_ours(&sub, opts)).unwrap();
        assert!(bag.warnings.is_empty(), "{:?}", bag.warnings);
        assert_eq!(bag.topic("/s/pose").unwrap().count, 4000);
        assert_eq!(bag.topic("/s/joint_states").unwrap().count, 400);
        if split.is_some() {
            assert!(bag.files.len() >= 2, "split into {} files", bag.files.len());
        }
        let want = match (compress, lz4) {
            (true, false) => "zstd",
            (true, true) => "lz4",
            _ => "",
        };
        assert!(bag
            .files
            .iter()
            .all(|f| f.compression.contains(want) && f.profile == "ros2"));
        // Messages in time order across files, values exact.
        let xs: Vec<f64> = bag
            .messages
            .iter()
            .filter_map(|m| match &m.msg {
                Decoded::Pose(p) => Some(p.pose.position.x),
                _ => None,
            })
            .collect();
        assert!(xs.iter().enumerate().all(|(k, &x)| x == 1e-6 * k as f64));
        assert!((bag.duration_s() - 3.999).abs() < 1e-12);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn truncated_and_corrupted_bags_give_partial_results_with_warnings() {
    let dir = scratch("bad");
    let bag = write_ours(
        &dir,
        WriterOptions {
            chunk_size: 16 * 1024,
            ..Default::default()
        },
    );
    let file = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .unwrap();
    let bytes = std::fs::read(&file).unwrap();
    let single = dir.join("one.mcap");
    // Truncated at 60 %: the chunks before the cut survive, in order, values intact.
    std::fs::write(&single, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let b = read_bag(&single).unwrap();
    let n = b.topic("/s/pose").unwrap().count;
    assert!(n > 1000 && n < 4000, "{n} poses survive");
    assert!(!b.files[0].complete);
    assert!(
        b.warnings.iter().any(|w| w.contains("reading stopped")),
        "{:?}",
        b.warnings
    );
    assert!(b
        .messages
        .iter()
        .filter_map(|m| match &m.msg {
            Decoded::Pose(p) => Some(p.pose.position.x),
            _ => None,
        })
        .enumerate()
        .all(|(k, x)| x == 1e-6 * k as f64));
    // Corrupted bytes inside one chunk: that chunk is skipped (CRC), the others are kept.
    let mut bad = bytes.clone();
    let mid = bytes.len() / 2;
    for b in &mut bad[mid..mid + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(&single, &bad).unwrap();
    let b = read_bag(&single).unwrap();
    let n = b.topic("/s/pose").unwrap().count;
    assert!(n >= 1500 && n < 4000, "{n} poses kept");
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("corrupted") || w.contains("stopped")),
        "{:?}",
        b.warnings
    );
    // The directory form without metadata.yaml (killed recorder) still reads every .mcap.
    std::fs::remove_file(bag.join("metadata.yaml")).unwrap();
    let b = read_bag(&bag).unwrap();
    assert_eq!(b.topic("/s/pose").unwrap().count, 4000);
    assert!(b.warnings.iter().any(|w| w.contains("no metadata.yaml")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn empty_and_foreign_files_are_clear_errors() {
    let dir = scratch("empty");
    let empty = dir.join("empty.mcap");
    std::fs::write(&empty, b"").unwrap();
    let e = read_bag(&empty).unwrap_err();
    assert!(
        matches!(e, ReadError::Empty { .. }) && e.to_string().contains("empty.mcap"),
        "{e}"
    );
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, b"this is not an MCAP file at all, just text").unwrap();
    let e = read_bag(&junk).unwrap_err().to_string();
    assert!(
        e.contains("not an MCAP") || e.contains("no readable"),
        "{e}"
    );
    // A closed bag with a topic and no message.
    let bag = dir.join("nomsg");
    let mut w = BagWriter::create(&bag, WriterOptions::default()).unwrap();
    w.add_topic::<PoseStamped>("/s/pose", Reliability::Reliable, 1)
        .unwrap();
    w.finish().unwrap();
    let e = read_bag(&bag).unwrap_err().to_string();
    assert!(
        e.contains("no readable messages") && e.contains("nomsg"),
        "{e}"
    );
    let e = read_bag(&dir.join("missing")).unwrap_err().to_string();
    assert!(e.contains("no such bag"), "{e}");
    let hollow = dir.join("hollow");
    std::fs::create_dir_all(&hollow).unwrap();
    let e = read_bag(&hollow).unwrap_err().to_string();
    assert!(e.contains("no .mcap file"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
