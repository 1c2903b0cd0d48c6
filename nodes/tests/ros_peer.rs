//! The outside world is a real ROS 2 peer: rclpy + Fast DDS from PyPI (installed into .venv by
//! scripts/test.sh). Each test uses its own DDS domain so tests can run in parallel.

use std::process::Command;

mod harness;

use harness::*;

#[test]
fn rclpy_peer_drives_the_planar_node_set() {
    let _one_at_a_time = serial();
    let dom = domain(1);
    let roles: Vec<&str> = PLANAR.iter().copied().chain(["trajectory"]).collect();
    let mut nodes = start(&dom, &roles, |_| vec![]);
    let mut env = expected_graph("planar_3dof", &roles);
    env.push((
        "FLEXSTAGE_CONTROLLER_PID",
        nodes.pid("controller").to_string(),
    ));
    peer(&dom, "planar_peer.py", &env);
    // Only the controller was killed by the peer.
    assert_alive(&mut nodes, "controller");
}

#[test]
fn rclpy_peer_drives_the_dfm_node_set() {
    let _one_at_a_time = serial();
    let dom = domain(4);
    // The nodes read their sections of the shipped params file, as `flexstage launch` does.
    let file = workspace().join("params/dfm_1dof.yaml");
    let dfm_args = |_: &str| {
        let a = ["--stage", "dfm_1dof", "--ros-args", "-r", "__ns:=/dfm_1dof"];
        let mut a: Vec<String> = a.map(String::from).to_vec();
        a.extend(["--params-file".into(), file.to_str().unwrap().into()]);
        a
    };
    let mut nodes = start(&dom, &DFM, dfm_args);
    peer(&dom, "dfm_peer.py", &expected_graph("dfm_1dof", &DFM));
    assert_alive(&mut nodes, "");
}

/// The planar set under `use_sim_time`, stage_sim owning /clock at `rtf` (a cap in lockstep);
/// the peer checks the achieved factor is in `rtf_min..1.1·rtf` and the loop settles.
fn sim_time_run(dom_offset: u32, rtf: &str, rtf_min: &str) {
    let _one_at_a_time = serial();
    let dom = domain(dom_offset);
    let _nodes = start(&dom, &PLANAR, |n| {
        let mut a: Vec<String> = ["--ros-args", "-p"].map(String::from).to_vec();
        if n == "stage_sim" {
            a.extend(["publish_clock:=true".into(), "-p".into()]);
            a.push(format!("real_time_factor:={rtf}"));
        } else {
            a.push("use_sim_time:=true".into());
        }
        a
    });
    let env = [
        ("FLEXSTAGE_RTF", rtf.into()),
        ("FLEXSTAGE_RTF_MIN", rtf_min.into()),
    ];
    peer(&dom, "simtime_peer.py", &env);
}

#[test]
fn use_sim_time_nodes_follow_a_clock_slower_than_real_time() {
    sim_time_run(5, "0.5", "0.4");
}

/// real_time_factor 2 is a cap: lockstep through five DDS hops per step reaches ≈ 0.6–1.1×
/// on 2 cores (measured), so this asserts correctness (one clock, settling) at whatever speed
/// the machine gives, not the speed.
#[test]
fn use_sim_time_lockstep_settles_under_a_2x_cap() {
    sim_time_run(9, "2.0", "0.2");
}

#[test]
fn stale_pose_makes_the_controller_hold() {
    let _one_at_a_time = serial();
    let dom = domain(6);
    let nodes = start(&dom, &PLANAR, |_| vec![]);
    peer(
        &dom,
        "stale_peer.py",
        &[(
            "FLEXSTAGE_FUSION_PID",
            nodes.pid("sensor_fusion").to_string(),
        )],
    );
}

#[test]
fn params_file_with_unknown_key_or_bad_type_fails_at_start_naming_file_and_key() {
    let dir = std::env::temp_dir().join(format!("flexstage-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unknown = dir.join("unknown.yaml");
    std::fs::write(
        &unknown,
        "controller:\n  ros__parameters:\n    kp: 1.0\n    kq: 2.0\n",
    )
    .unwrap();
    let bad_type = dir.join("badtype.yaml");
    std::fs::write(&bad_type, "/**:\n  ros__parameters:\n    ki: fast\n").unwrap();
    for (file, key) in [(&unknown, "kq"), (&bad_type, "ki")] {
        let out = Command::new(bin("controller"))
            .args(["--ros-args", "--params-file", file.to_str().unwrap()])
            .env("ROS_DOMAIN_ID", domain(2))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "controller started with {}",
            file.display()
        );
        assert!(
            err.contains(file.to_str().unwrap()) && err.contains(key),
            "message does not name file and key: {err}"
        );
    }
    // A DFM node's section of the stage file: a value out of range names file, node and key.
    let dfm = dir.join("dfm.yaml");
    std::fs::write(
        &dfm,
        "vcm_driver:\n  ros__parameters:\n    current_limit: -1.0\n",
    )
    .unwrap();
    let out = Command::new(bin("vcm_driver"))
        .args(["--stage", "dfm_1dof", "--ros-args", "--params-file"])
        .arg(&dfm)
        .env("ROS_DOMAIN_ID", domain(2))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains(dfm.to_str().unwrap())
            && err.contains("vcm_driver")
            && err.contains("current_limit"),
        "{err}"
    );
    // A -p override out of range is refused with the reason.
    let out = Command::new(bin("controller"))
        .args(["--ros-args", "-p", "mode:=open"])
        .env("ROS_DOMAIN_ID", domain(3))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("mode"), "{err}");
}

/// Issue 6 checks 1, 2, 5 and 4 against the tripod set (tests/peer/tripod_peer.py).
#[test]
fn rclpy_peer_drives_the_tripod_node_set() {
    let _one_at_a_time = serial();
    let dom = domain(7);
    let roles: Vec<&str> = TRIPOD.iter().copied().chain(["trajectory"]).collect();
    let mut nodes = start(&dom, &roles, stage_args("tripod_3axis"));
    let mut env = expected_graph("tripod_3axis", &roles);
    env.push((
        "FLEXSTAGE_CONTROLLER_PID",
        nodes.pid("controller").to_string(),
    ));
    peer(&dom, "tripod_peer.py", &env);
    assert_alive(&mut nodes, "controller");
}

/// Issue 6 checks 1, 2, 5 and 4 against the hexapod set with its CNC coarse axis
/// (tests/peer/hexapod_peer.py).
#[test]
fn rclpy_peer_drives_the_hexapod_node_set() {
    let _one_at_a_time = serial();
    let dom = domain(8);
    let roles = [
        "stage_sim",
        "hydraulic_valve_driver",
        "cnc_coarse_axis",
        "sensor_fusion",
        "kinematics",
        "controller",
        "trajectory",
    ];
    let mut nodes = start(&dom, &roles, stage_args("hexapod_6dof"));
    let mut env = expected_graph("hexapod_6dof", &roles);
    env.push((
        "FLEXSTAGE_CONTROLLER_PID",
        nodes.pid("controller").to_string(),
    ));
    peer(&dom, "hexapod_peer.py", &env);
    assert_alive(&mut nodes, "controller");
}
