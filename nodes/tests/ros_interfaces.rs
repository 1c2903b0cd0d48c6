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
