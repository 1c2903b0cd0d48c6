//! Bags written by the in-process simulation are read, message by message, by two readers
//! nobody here wrote: Python `rosbags` (rosbag2 directory) and `mcap` + `mcap-ros2-support`.

use std::path::PathBuf;
use std::process::Command;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn demo_bag_is_read_identically_by_rosbags_and_mcap() {
    let dir = std::env::temp_dir().join(format!("flexstage-bag-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bag = dir.join("circle");
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["demo", "--speed", "8", "--bag"])
        .arg(&bag)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let periods: u64 = text
        .lines()
        .find_map(|l| {
            l.split('(')
                .nth(1)
                .and_then(|r| r.split_whitespace().next())
                .and_then(|n| n.parse().ok())
        })
        .expect("demo prints the number of control periods");
    // Writing into an existing bag directory is refused (no data is overwritten).
    let again = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["demo", "--speed", "8", "--bag"])
        .arg(&bag)
        .output()
        .unwrap();
    assert!(
        !again.status.success()
            && String::from_utf8_lossy(&again.stderr).contains("already exists")
    );

    let py = workspace().join(".venv/bin/python");
    let r = Command::new(&py)
        .arg(workspace().join("tests/peer/bag_read.py"))
        .arg(&bag)
        .output()
        .expect("python readers (scripts/test.sh installs them)");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["profile"], "ros2");
    assert_eq!(
        v["metadata_records"],
        serde_json::json!(["flexstage_provenance"])
    );
    for (topic, ty) in [
        ("/planar_3dof/pose", "geometry_msgs/msg/PoseStamped"),
        ("/planar_3dof/setpoint", "geometry_msgs/msg/PoseStamped"),
        (
            "/planar_3dof/actuator_command",
            "flexstage_msgs/msg/ActuatorCommand",
        ),
        ("/planar_3dof/sensors", "flexstage_msgs/msg/SensorReadings"),
    ] {
        let a = &v["rosbags"][topic];
        let b = &v["mcap"][topic];
        assert_eq!(a["type"], ty);
        assert_eq!(b["type"], ty);
        assert_eq!(b["encoding"], "ros2msg");
        assert_eq!(b["qos"], true, "{topic} lacks offered_qos_profiles");
        assert_eq!(
            a["count"].as_u64().unwrap(),
            periods,
            "{topic}: one message per control period"
        );
        assert_eq!(a["count"], b["count"]);
        assert_eq!(a["first"], b["first"]);
        assert_eq!(a["last"], b["last"]);
    }
    // The last set-point is the circle's start point relative to home: (25 µm, 0).
    let last = &v["rosbags"]["/planar_3dof/setpoint"]["last"];
    assert!(
        (last[0].as_f64().unwrap() - 25e-6).abs() < 1e-12
            && last[1].as_f64().unwrap().abs() < 1e-12,
        "{last}"
    );
    // Provenance in metadata.yaml.
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(
        meta.contains("custom_data:") && meta.contains("\n    seed: '1'\n"),
        "{meta:.400}"
    );
    assert!(meta.contains("flexstage_dropped_messages"));
    let _ = std::fs::remove_dir_all(&dir);
}
