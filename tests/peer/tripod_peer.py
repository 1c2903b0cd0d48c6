"""Real ROS 2 peer (rclpy + Fast DDS) against the flexstage tripod node set (/tripod_3axis).

1. set-point z = 20 um, theta_x = 100 urad, theta_y = -50 urad: the fused pose settles within
   50 nm (z, and the rotations times the 120 mm line radius) — mean of the last 0.5 s;
2. graph and topic types as nodes/src/interface.rs;
5. NaN and z = 200 um set-points rejected with reasons on /diagnostics, the stage holds;
4. the controller process killed: apa_driver reports its safe state within 50 ms, and
   joint_states shows it: APA elongations held for the hold time, then ramped to zero.
"""
import os
import time

from peer_common import spin
from stage_peer import Stage, urdf_movable_joints

NS = "/tripod_3axis"
R_LINE_M = 0.12
st = Stage(NS)
from peer_common import wait_for  # noqa: E402
wait_for(lambda: st.poses, 30, NS + "/pose")
spin(2.0)

target = [0.0, 0.0, 20e-6, 100e-6, -50e-6, 0.0]
st.send(target)
# Settled = the mean of the last 0.5 s within 50 nm; checked every 0.5 s for up to 10 s (the
# flatness loop's integral converges in ~3 s unloaded, slower on a loaded machine).
deadline = time.time() + 10.0
spin(3.0)
while True:
    p = st.mean_pose(0.5)
    err = max(abs(p[2] - target[2]), R_LINE_M * abs(p[3] - target[3]), R_LINE_M * abs(p[4] - target[4]))
    if err <= 50e-9 or time.time() > deadline:
        break
    spin(0.5)
if err > 50e-9:
    st.fail(f"pose {p} is {err*1e9:.1f} nm from the set-point (> 50 nm)")
true_z = [j["platform_z"] for t, j in st.joints if t > time.time() - 0.5]
print(f"ok: tripod set-point reached within {err*1e9:.2f} nm (z error {abs(p[2]-target[2])*1e9:.2f} nm, "
      f"theta_x {abs(p[3]-target[3])*1e6:.4f} urad, theta_y {abs(p[4]-target[4])*1e6:.4f} urad); "
      f"simulator truth z - set-point (joint_states): {(sum(true_z)/max(len(true_z),1)-target[2])*1e9:.1f} nm", flush=True)

n_nodes, n_topics = st.check_graph()
names = set(st.joints[-1][1]) if st.joints else set()
want = urdf_movable_joints("tripod_3axis")
if names != want:
    st.fail(f"joint_states names {sorted(names)}, expected the URDF joints {sorted(want)}")
print(f"ok: tripod graph: {n_nodes} nodes, {n_topics} topics with the documented types, URDF joint names", flush=True)

moved = st.check_rejections([0.0, 0.0, 200e-6, 0.0, 0.0, 0.0], 50e-9, R_LINE_M)
print(f"ok: tripod NaN and z = 200 um set-points rejected with reasons; stage held ({moved*1e9:.2f} nm)", flush=True)

apa_before = st.joints[-1][1]["apa_a"]
t_kill, latency = st.kill_and_time_watchdog(int(os.environ["FLEXSTAGE_CONTROLLER_PID"]), "apa_driver")
if latency > 0.05:
    st.fail(f"safe state reported after {latency*1e3:.1f} ms (> 50 ms)")
spin(0.3)
held = [j["apa_a"] for t, j in st.joints if t_kill + 0.1 < t < t_kill + 0.35]
spin(2.7)
end = [j for t, j in st.joints if t > time.time() - 0.2]
if not held or not end:
    st.fail("joint_states stopped after the controller was killed")
# Held: the samples agree with each other within 2 % (the APA's vibration), and with the last
# sample before the kill within 5 % (that one is up to a joint_states period stale).
held_mid = sorted(held)[len(held) // 2]
if max(abs(h - held_mid) for h in held) > 0.02 * abs(held_mid) or abs(held_mid - apa_before) > 0.05 * abs(apa_before):
    st.fail(f"APA a not held during the hold time: {apa_before:.4e} -> {held}")
if abs(end[-1]["apa_a"]) > 0.1 * abs(apa_before) or abs(end[-1]["platform_z"]) > 2e-6:
    st.fail(f"not ramped to zero: apa_a {end[-1]['apa_a']:.3e} m, z {end[-1]['platform_z']:.3e} m")
print(f"ok: tripod controller killed: apa_driver safe state on /diagnostics after {latency*1e3:.1f} ms; "
      f"joint_states: apa_a held at {apa_before*1e6:.2f} um, then ramped to {end[-1]['apa_a']*1e6:.3f} um "
      f"(z {end[-1]['platform_z']*1e6:.3f} um)", flush=True)
print("peer: all checks passed")
