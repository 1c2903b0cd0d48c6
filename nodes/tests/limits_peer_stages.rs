//! Issue 16 part 1 and issue 17 part 2 from a real ROS 2 peer for the stages other than the
//! planar one (nodes/tests/limits_peer.rs): huge gains and a raised hard limit set live, an
//! unreachable set-point, 10 000 set-points at 11 kHz, 1000 NaN set-points; the stage stays
//! inside its hard limits, every refusal is counted on /diagnostics, and it still moves and
//! settles on target afterwards (tests/peer/limits_peer_stage.py).

mod harness;

use harness::*;

fn run(stage: &'static str, roles: &[&str], dom_offset: u32) {
    let _one_at_a_time = serial();
    let mut env = interfaces_env();
    env.push(("FLEXSTAGE_STAGE", stage.to_string()));
    let dom = domain(dom_offset);
    let mut nodes = start(&dom, roles, stage_args(stage));
    peer(&dom, "limits_peer_stage.py", &env);
    assert_alive(&mut nodes, "");
}

#[test]
fn hostile_gains_setpoints_and_floods_leave_the_dfm_stage_inside_its_stroke() {
    let roles = [
        "stage_sim",
        "vcm_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
    ];
    run("dfm_1dof", &roles, 22);
}

#[test]
fn hostile_k_fl_setpoints_and_floods_leave_the_tripod_inside_its_apa_strokes() {
    let roles = [
        "stage_sim",
        "apa_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
    ];
    run("tripod_3axis", &roles, 27);
}

#[test]
fn hostile_pose_gains_setpoints_and_floods_leave_the_hexapod_inside_its_leg_strokes() {
    let roles = [
        "stage_sim",
        "hydraulic_valve_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
    ];
    run("hexapod_6dof", &roles, 33);
}
