//! Bag channels carry the RIHS01 type hash in `topic_type_hash`, as rosbag2 ≥ Iron writes it.
//! The hashes themselves are checked against the rosidl generator in msgs/tests/type_hash.rs.

use flexstage_msgs::definitions::schema_text;
use flexstage_msgs::type_hash::known_type_hash;
use flexstage_msgs::*;
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{BagWriter, WriterOptions};

#[test]
fn every_channel_carries_its_type_hash_and_an_unparsable_schema_an_empty_one() {
    let dir = std::env::temp_dir().join(format!("flexstage-typehash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut w = BagWriter::create(&dir, WriterOptions::default()).unwrap();
    let be = Reliability::BestEffort;
    w.add_topic::<PoseStamped>("/pose", be, 5).unwrap();
    w.add_topic::<JointState>("/joint_states", be, 5).unwrap();
    w.add_topic::<Clock>("/clock", be, 1).unwrap();
    w.add_topic::<DiagnosticArray>("/diagnostics", be, 10)
        .unwrap();
    w.add_topic::<ActuatorCommand>("/actuator_command", be, 10)
        .unwrap();
    w.add_topic::<ActuatorState>("/actuator_state", be, 5)
        .unwrap();
    w.add_topic::<SensorReadings>("/sensors", be, 5).unwrap();
    w.add_topic::<TaskCommand>("/task_command", be, 10).unwrap();
    let log = schema_text("rcl_interfaces/Log").unwrap();
    w.add_topic_raw("/rosout", "rcl_interfaces/msg/Log", &log, "")
        .unwrap();
    // A schema missing a dependency: recorded, hash left empty.
    w.add_topic_raw("/odd", "x/msg/Odd", "y/msg/Missing m\n", "")
        .unwrap();
    let path = w.finish().unwrap();
    let mut checked = 0;
    for f in std::fs::read_dir(&path).unwrap() {
        let f = f.unwrap().path();
        if f.extension().and_then(|e| e.to_str()) != Some("mcap") {
            continue;
        }
        let buf = std::fs::read(&f).unwrap();
        let summary = mcap::Summary::read(&buf).unwrap().expect("summary");
        for c in summary.channels.values() {
            let ty = &c.schema.as_ref().unwrap().name;
            let hash = c.metadata.get("topic_type_hash").expect("topic_type_hash");
            if c.topic == "/odd" {
                assert_eq!(hash, "");
            } else {
                assert_eq!(hash, &known_type_hash(ty).unwrap(), "{}", c.topic);
                assert!(hash.starts_with("RIHS01_") && hash.len() == 71, "{hash}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 10);
    let _ = std::fs::remove_dir_all(&dir);
}
