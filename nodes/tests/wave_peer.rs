//! Issue 17 part 3 from a real ROS 2 peer: the trajectory node's wave generator, started and
//! stopped by parameter, its trigger events on `wave_trigger` on the ticks the table says and
//! stamped like their tick's set-point (tests/peer/wave_peer.py).

mod harness;

use harness::*;

#[test]
fn wave_generator_starts_stops_and_triggers_on_its_ticks() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(25);
    let mut nodes = start(&dom, &["trajectory"], |_| vec![]);
    peer(&dom, "wave_peer.py", &env);
    assert_alive(&mut nodes, "");
}
