//! Issue 16 part 1 and issue 17 part 2 from a real ROS 2 peer for the stages other than the
//! planar one (nodes/tests/limits_peer.rs): huge gains and a raised hard limit set live, an
//! unreachable set-point, 10 000 set-points at 11 kHz, 1000 NaN set-points; the stage stays
//! inside its hard limits, every refusal is counted on /diagnostics, and it still moves and
//! settles on target afterwards (tests/peer/limits_peer_stage.py). And a sensor taken out of
//! its measuring range by a set-point, with stage_sim's range narrowed: flagged readings, a trip
//! to the safe state, the readings back, re-armed by the next set-point
//! (tests/peer/limits_range_peer.py). And a miswired actuator (stage_sim's fault case): the
//! saturation guard trips to the safe state, again after a re-arm, and the stage runs once the
//! fault is removed live (tests/peer/limits_diverge_peer.py).

mod harness;

use flexstage_nodes::hexapod;
use harness::*;
use nalgebra::Vector6;

fn run(stage: &'static str, roles: &[&str], dom_offset: u32) {
    run_with(stage, roles, dom_offset, "limits_peer_stage.py", &[]);
}

/// `script` against `stage`'s node set, stage_sim with the extra `-p` rules `sim`.
fn run_with(stage: &'static str, roles: &[&str], dom_offset: u32, script: &str, sim: &[String]) {
    run_env(stage, roles, dom_offset, script, (sim, &[]), &[]);
}

/// [`run_with`] with the `-p` rules `every` given to every role too, the peer given the
/// environment `extra`.
fn run_env(
    stage: &'static str,
    roles: &[&str],
    dom_offset: u32,
    script: &str,
    (sim, every): (&[String], &[String]),
    extra: &[(&'static str, String)],
) {
    let _one_at_a_time = serial();
    let mut env = interfaces_env();
    env.push(("FLEXSTAGE_STAGE", stage.to_string()));
    env.extend(extra.iter().cloned());
    let mut dom = domain(dom_offset);
    if dom == "177" {
        // The lead engineer's soak domain this session.
        dom = domain(dom_offset + 1);
    }
    let base = stage_args(stage);
    let args = |role: &str| {
        let mut a = base(role);
        let own: &[String] = if role == "stage_sim" { sim } else { &[] };
        for rule in every.iter().chain(own) {
            a.extend(["-p".to_string(), rule.clone()]);
        }
        a
    };
    let mut nodes = start(&dom, roles, args);
    peer(&dom, script, &env);
    assert_alive(&mut nodes, "");
}

/// In lockstep under simulated time (crate::lockstep: stage_sim owns /clock, each node wakes on
/// its input), so that the loop's delay is one period whatever the load: on the wall clock the
/// 2 kHz chain of five processes beside a peer flooding at 11 kHz lost its loop now and then
/// on a loaded 2-core machine (29 divergence trips in one CI run, none alone), and then the
/// case measured the load, not the limits.
#[test]
fn hostile_gains_setpoints_and_floods_leave_the_dfm_stage_inside_its_stroke() {
    let roles = DFM;
    let sim = ["publish_clock:=true".to_string()];
    let every = ["use_sim_time:=true".to_string()];
    run_env(
        "dfm_1dof",
        &roles,
        22,
        "limits_peer_stage.py",
        (&sim, &every),
        &[],
    );
}

#[test]
fn hostile_k_fl_setpoints_and_floods_leave_the_tripod_inside_its_apa_strokes() {
    let roles = TRIPOD;
    run("tripod_3axis", &roles, 27);
}

#[test]
fn hostile_pose_gains_setpoints_and_floods_leave_the_hexapod_inside_its_leg_strokes() {
    let roles = HEXAPOD;
    run("hexapod_6dof", &roles, 33);
}

/// The probes' range narrowed so that home is inside it and a 4 µm lift is not: the probe
/// displacements from rest, d = R_m·(Δ + home) (the fusion's map, inverted), put the range's
/// half just between the largest at home and the largest after the lift.
fn hexapod_probe_range_for_a_4um_lift() -> f64 {
    let s = hexapod::setup().expect("hexapod setup");
    let home = hexapod::home_pose(&s).expect("home pose");
    let rm = s.rm();
    let at_home = rm * home;
    let lifted = rm * (home + Vector6::new(0.0, 0.0, 4e-6, 0.0, 0.0, 0.0));
    let h = at_home.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let l = lifted.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        l - h > 2e-6,
        "a 4 µm lift moves the probes only {:.3e} m past home's {h:.3e} m",
        l - h
    );
    2.0 * (h + 0.5 * (l - h))
}

#[test]
fn a_probe_out_of_range_trips_the_hexapod_home_and_a_new_setpoint_rearms_it() {
    let roles = HEXAPOD;
    let range = hexapod_probe_range_for_a_4um_lift();
    println!("probe_range_m {range:.4e}");
    let sim = [format!("probe_range_m:={range:e}")];
    run_with("hexapod_6dof", &roles, 37, "limits_range_peer.py", &sim);
}

#[test]
fn an_accelerometer_out_of_range_trips_the_tripod_to_rest_and_a_new_setpoint_rearms_it() {
    let roles = TRIPOD;
    let sim = [format!(
        "accelerometer.range_m_per_s2:={TRIPOD_ACCEL_RANGE:?}"
    )];
    // The peer's quiet level before the re-arm is a quarter of this range.
    let env = [("FLEXSTAGE_SENSOR_RANGE", format!("{TRIPOD_ACCEL_RANGE:e}"))];
    run_env(
        "tripod_3axis",
        &roles,
        41,
        "limits_range_peer.py",
        (&sim, &[]),
        &env,
    );
}

/// The accelerometers' range for the tripod case [m/s²] (the file's is 490). Peaks on `sensors`
/// with the file's range, four rounds on an idle machine: holding 0.007, a 0.5 µm move
/// 0.03–0.07, 2 µm 0.08–0.22, 40 µm 1.3–4.5 (the steps ring the plate's z mode, damped by the
/// R_e shunt alone). 0.6 lies a factor ≥ 2 under the 40 µm move and ≥ 8 over the 0.5 µm move
/// after the re-arm (tests/peer/limits_range_peer.py waits for the trip's ring to fall under a
/// quarter of it first).
const TRIPOD_ACCEL_RANGE: f64 = 0.6;

/// APA c's leads swapped (`apa_wiring` −1): the loop the model describes drives it the wrong
/// way until `apa_driver` clamps it.
#[test]
fn a_swapped_apa_trips_the_tripod_to_rest_again_after_a_rearm_and_it_runs_once_rewired() {
    let roles = TRIPOD;
    let sim = ["apa_wiring:=[1.0, 1.0, -1.0]".to_string()];
    run_with("tripod_3axis", &roles, 45, "limits_diverge_peer.py", &sim);
}

/// Leg 1's valve coil swapped (`valve_wiring` −1): that leg's own loop runs away to the end
/// of its pressure range.
#[test]
fn a_swapped_valve_coil_trips_the_hexapod_home_again_after_a_rearm_and_it_runs_once_rewired() {
    let roles = HEXAPOD;
    let sim = ["valve_wiring:=[-1.0, 1.0, 1.0, 1.0, 1.0, 1.0]".to_string()];
    run_with("hexapod_6dof", &roles, 49, "limits_diverge_peer.py", &sim);
}

/// The edge of the hexapod's reach along a 4 µm lift with pitch = yaw = t [rad]: the largest t
/// the controller's own set-point check (`HexapodLimits::check_setpoint`, with the params
/// file's margin) accepts, by bisection to 1 nrad; and the check's refusal just past it.
fn hexapod_reach_edge_for_a_4um_lift() -> f64 {
    use flexstage_core::limits::hexapod::HexapodLimits;
    let s = hexapod::setup().expect("hexapod setup");
    let p = s.params.controller.clone();
    let l = HexapodLimits::new(&s, &p).expect("limits");
    let margin = l.setpoint_margin(&p).expect("margin");
    let at = |t: f64| l.check_setpoint(&p, &margin, [0.0, 0.0, 4e-6, 0.0, t, t]);
    let (mut lo, mut hi) = (0.0, 44e-6);
    assert!(at(lo).is_ok());
    assert_eq!(at(hi).unwrap_err().0, "unreachable");
    while hi - lo > 1e-9 {
        let mid = 0.5 * (lo + hi);
        match at(mid) {
            Ok(_) => lo = mid,
            Err(_) => hi = mid,
        }
    }
    assert_eq!(at(lo + 2e-9).unwrap_err().0, "unreachable");
    lo
}

/// A set-point the reach check accepts at the edge of the legs' usable strokes: the pose
/// command (reference + the integral of the model error) then needs more than that stroke.
#[test]
fn a_setpoint_at_the_edge_of_reach_clamps_the_hexapod_command_inside_the_leg_strokes() {
    let roles = HEXAPOD;
    let edge = hexapod_reach_edge_for_a_4um_lift();
    println!(
        "edge of reach: pitch = yaw = {:.3} µrad with a 4 µm lift",
        edge * 1e6
    );
    let env = [("FLEXSTAGE_REACH_EDGE_RAD", format!("{edge:e}"))];
    run_env(
        "hexapod_6dof",
        &roles,
        53,
        "limits_clamp_peer.py",
        (&[], &[]),
        &env,
    );
}
