//! Issue 16 part 1 and issue 17 part 2 from a real ROS 2 peer: the hostile cases of issue 16
//! (kp = 1e9, ki = 1e9, max_offset_m = 1.0 live, the unreachable (63, 63) µm / 2.9 mrad
//! set-point, 10 000 set-points at 11 kHz, 1000 NaN set-points) against the planar node set,
//! asserting the stage stays inside its hard limits and the probes in range, every refusal
//! counted on /diagnostics, and the "move and wait until on target" pattern of docs/limits.md
//! (tests/peer/limits_peer.py).

mod harness;

use harness::*;

#[test]
fn hostile_gains_setpoints_and_floods_leave_the_planar_stage_inside_its_limits() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(21);
    let mut nodes = start(&dom, &PLANAR, |_| vec![]);
    peer(&dom, "limits_peer.py", &env);
    assert_alive(&mut nodes, "");
}
