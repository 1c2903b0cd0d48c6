"""Real ROS 2 peer (rclpy + Fast DDS) against the flexstage hexapod node set (/hexapod_6dof).

1. set-point x = 1 um, z = 3 um, roll = 5 urad from home: the probe-measured pose settles
   within 50 nm in translation (and 50 nm at the 0.1 m probe lever in rotation) — mean of the
   last second. 50 nm is reachable here: the probes' 15 nm RMS noise averages out over 1000
   samples, and the outer pose loop removes the nominal model's error (geometry, influence
   matrix, leg hysteresis); it takes seconds because the leg loops cross over at 11 rad/s;
2. graph and topic types as nodes/src/interface.rs (with cnc_coarse_axis and its coarse_axis topic);
5. NaN and x = 50 um set-points rejected with reasons on /diagnostics, the stage holds;
4. the controller killed: hydraulic_valve_driver reports its safe state within 50 ms and the
   legs hold their elongation (joint_states) during the hold time.
"""
import os
import time

from peer_common import spin, wait_for
from stage_peer import Stage, urdf_movable_joints

NS = "/hexapod_6dof"
LEVER_M = 0.1
st = Stage(NS)
wait_for(lambda: st.poses, 30, NS + "/pose")
spin(3.0)

target = [1e-6, 0.0, 3e-6, 5e-6, 0.0, 0.0]
st.send(target)
spin(10.0)
p = st.mean_pose(1.0)
t_err = max(abs(p[i] - target[i]) for i in range(3))
r_err = LEVER_M * max(abs(p[i] - target[i]) for i in range(3, 6))
if max(t_err, r_err) > 50e-9:
    st.fail(f"pose {p} is {t_err*1e9:.1f} nm / {r_err*1e9:.1f} nm (rotation at 0.1 m) from the set-point (> 50 nm)")
print(f"ok: hexapod set-point reached within {t_err*1e9:.2f} nm (translation), {r_err*1e9:.2f} nm (rotation x 0.1 m)", flush=True)

n_nodes, n_topics = st.check_graph()
names = set(st.joints[-1][1]) if st.joints else set()
want = urdf_movable_joints("hexapod_6dof")
if names != want:
    st.fail(f"joint_states names {sorted(names)}, expected the URDF joints {sorted(want)}")
print(f"ok: hexapod graph: {n_nodes} nodes, {n_topics} topics with the documented types, URDF joint names", flush=True)

moved = st.check_rejections([50e-6, 0.0, 0.0, 0.0, 0.0, 0.0], 50e-9, LEVER_M)
print(f"ok: hexapod NaN and x = 50 um set-points rejected with reasons; stage held ({moved*1e9:.2f} nm)", flush=True)

legs_before = st.joints[-1][1]
t_kill, latency = st.kill_and_time_watchdog(int(os.environ["FLEXSTAGE_CONTROLLER_PID"]), "hydraulic_valve_driver")
if latency > 0.05:
    st.fail(f"safe state reported after {latency*1e3:.1f} ms (> 50 ms)")
spin(0.35)
held = [j for t, j in st.joints if t_kill + 0.1 < t < t_kill + 0.4]
if not held:
    st.fail("joint_states stopped after the controller was killed")
legs = [k for k in legs_before if k.endswith("_actuator")]
drift = max(abs(j[k] - legs_before[k]) for j in held for k in legs)
# 100 nm: the held demand still carries the last PI output's noise through the valve and
# leg hysteresis (26 nm seen), against legs standing 3 um and more from rest.
if drift > 100e-9:
    st.fail(f"legs drifted {drift*1e9:.1f} nm during the hold time")
print(f"ok: hexapod controller killed: valve driver safe state on /diagnostics after {latency*1e3:.1f} ms; "
      f"legs held within {drift*1e9:.2f} nm", flush=True)
print("peer: all checks passed")
