//! `joint_states` names every non-fixed joint of the stage's URDF, with the URDF's names (the
//! URDF read here with roxmltree, not through the stage code), and finite positions.

mod harness;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use flexstage_msgs::JointState;
use flexstage_nodes::shell::{sensor_qos, Shell};
use harness::*;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
struct NoParams {}

/// The non-fixed joints of `urdf/<stage>.urdf`, in file order.
fn urdf_joints(stage: &str) -> Vec<String> {
    let text = std::fs::read_to_string(workspace().join(format!("urdf/{stage}.urdf"))).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("joint") && n.attribute("type") != Some("fixed"))
        .filter_map(|n| n.attribute("name").map(String::from))
        .collect()
}

fn published_joints(stage: &'static str, offset: u32) -> JointState {
    let _one = serial();
    let dom = domain(offset);
    std::env::set_var("ROS_DOMAIN_ID", &dom);
    let _nodes = start(&dom, &["stage_sim"], stage_args(stage));
    let stop = Arc::new(AtomicBool::new(false));
    let (mut sh, _) =
        Shell::start::<NoParams>("joint_probe", &format!("/{stage}"), &[], |_| Ok(()), stop)
            .unwrap();
    let sub = sh
        .subscription::<JointState>("joint_states", &sensor_qos())
        .unwrap();
    let end = Instant::now() + Duration::from_secs(60);
    loop {
        if let Ok(Some((m, _))) = sub.take() {
            return m;
        }
        assert!(Instant::now() < end, "{stage}: no joint_states within 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn check(stage: &'static str, offset: u32) {
    let want = urdf_joints(stage);
    let m = published_joints(stage, offset);
    let mut got = m.name.clone();
    let mut sorted_want = want.clone();
    got.sort();
    sorted_want.sort();
    assert_eq!(
        got, sorted_want,
        "{stage}: joint_states vs the URDF's non-fixed joints"
    );
    assert_eq!(m.position.len(), m.name.len(), "{stage}: positions");
    assert!(
        m.position.iter().all(|p| p.is_finite()),
        "{stage}: {:?}",
        m.position
    );
    assert!(
        m.velocity.is_empty() || m.velocity.len() == m.name.len(),
        "{stage}: velocities"
    );
}

#[test]
fn planar_joint_states_are_the_urdf_joints() {
    check("planar_3dof", 31);
}

#[test]
fn dfm_joint_states_are_the_urdf_joints() {
    check("dfm_1dof", 32);
}

#[test]
fn tripod_joint_states_are_the_urdf_joints() {
    check("tripod_3axis", 33);
}

#[test]
fn hexapod_joint_states_are_the_urdf_joints() {
    check("hexapod_6dof", 34);
}
