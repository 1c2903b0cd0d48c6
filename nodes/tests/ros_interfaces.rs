//! flexstage_msgs as ROS 2's own tools build it: colcon + rosidl generators from PyPI
//! (scripts/install_ros_interfaces.sh), the generated Python types used by a real rclpy peer
//! against the live node set.

mod harness;

use harness::*;

/// The peer decodes actuator_command, actuator_state, sensors and task_command of the planar
/// set with the generated types, then stops the controller and commands `kinematics` itself.
#[test]
fn rclpy_peer_with_generated_flexstage_msgs_decodes_and_commands_the_planar_set() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(11);
    // The peer publishes every 10 ms from Python: a 0.5 s watchdog (620 periods) keeps the
    // driver out of its safe state through the peer's scheduling gaps on a loaded machine.
    let nodes = start(&dom, &PLANAR, |n| match n {
        "ppca_driver" => ["--ros-args", "-p", "watchdog_periods:=620"]
            .map(String::from)
            .to_vec(),
        _ => vec![],
    });
    let mut env: Vec<(&str, String)> = env;
    env.push((
        "FLEXSTAGE_CONTROLLER_PID",
        nodes.pid("controller").to_string(),
    ));
    peer(&dom, "msgs_peer.py", &env);
}

/// REP-2006 through lifecycle_msgs service clients (as `ros2 lifecycle` uses them) against
/// the planar set with a managed driver and controller (tests/peer/lifecycle_peer.py).
#[test]
fn rclpy_lifecycle_client_configures_activates_and_deactivates_driver_and_controller() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(12);
    let mut nodes = start(&dom, &PLANAR, |n| match n {
        "ppca_driver" | "controller" => vec!["--managed".into()],
        _ => vec![],
    });
    peer(&dom, "lifecycle_peer.py", &env);
    assert_alive(&mut nodes, "");
}

/// `launch::processes` starts the planar set with its driver and controller managed and
/// brings them up (configure all, activate the driver, then the controller); the rclpy peer
/// finds both active and the loop working, and ros2-client's lifecycle client reads the
/// REP-2006 transition graph (25 transitions) from the driver.
#[test]
fn launcher_brings_the_managed_planar_set_up_in_order() {
    use flexstage_nodes::lifecycle::client::LifecycleClient;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    use std::time::Duration;

    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(13);
    std::env::set_var("ROS_DOMAIN_ID", &dom);
    let stop = Arc::new(AtomicBool::new(false));
    let bins = std::path::Path::new(bin("stage_sim"))
        .parent()
        .unwrap()
        .to_path_buf();
    let s = stop.clone();
    let launcher = std::thread::spawn(move || {
        flexstage_nodes::launch::processes(
            "planar_3dof",
            &flexstage_nodes::launch::Programs::RoleBinaries(bins),
            &[],
            &Default::default(),
            s,
        )
    });
    let graph = {
        let fqn = "/planar_3dof/ppca_driver".to_string();
        let c = LifecycleClient::new(std::slice::from_ref(&fqn), stop.clone()).unwrap();
        c.transition_graph(&fqn, Duration::from_secs(40))
    };
    peer(&dom, "launch_peer.py", &env);
    stop.store(true, Ordering::Relaxed);
    let result = launcher.join().unwrap();
    let graph = graph.unwrap();
    assert_eq!(graph.len(), 25);
    let deactivate = graph.iter().find(|t| t.transition.id == 4).unwrap();
    assert_eq!(
        (
            deactivate.start_state.label.as_str(),
            deactivate.goal_state.label.as_str()
        ),
        ("active", "deactivating")
    );
    result.unwrap();
}

/// docs/interfaces.md "The commands users type": every `ros2` line run through rclpy as the
/// ros2cli verb does it, against the planar set (unmanaged start: drivers and controllers
/// active, lifecycle services still served).
#[test]
fn docs_commands_work_as_written() {
    let _one_at_a_time = serial();
    let mut env = interfaces_env();
    let doc = workspace().join("docs/interfaces.md");
    env.push(("FLEXSTAGE_DOC", doc.to_string_lossy().into_owned()));
    let dom = domain(14);
    let mut nodes = start(&dom, &PLANAR, |_| vec![]);
    peer(&dom, "docs_commands_peer.py", &env);
    assert_alive(&mut nodes, "");
}

/// The other stages' managed drivers (VCM, APA, hydraulic valve) and controllers through the
/// same lifecycle (tests/peer/stage_lifecycle_peer.py).
#[test]
fn every_stage_s_driver_and_controller_are_managed_nodes() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    for (i, (stage, driver, roles)) in [
        (
            "dfm_1dof",
            "vcm_driver",
            &[
                "stage_sim",
                "vcm_driver",
                "sensor_fusion",
                "kinematics",
                "controller",
            ][..],
        ),
        (
            "tripod_3axis",
            "apa_driver",
            &[
                "stage_sim",
                "apa_driver",
                "sensor_fusion",
                "kinematics",
                "controller",
            ][..],
        ),
        (
            "hexapod_6dof",
            "hydraulic_valve_driver",
            &[
                "stage_sim",
                "hydraulic_valve_driver",
                "cnc_coarse_axis",
                "sensor_fusion",
                "kinematics",
                "controller",
            ][..],
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let dom = domain(15 + i as u32);
        let args = stage_args(stage);
        let mut nodes = start(&dom, roles, |n| {
            let mut a = args(n);
            if n == driver || n == "controller" {
                a.insert(2, "--managed".into());
            }
            a
        });
        let mut e = env.clone();
        e.push(("FLEXSTAGE_NS", format!("/{stage}")));
        e.push(("FLEXSTAGE_DRIVER", driver.to_string()));
        peer(&dom, "stage_lifecycle_peer.py", &e);
        assert_alive(&mut nodes, "");
    }
}
