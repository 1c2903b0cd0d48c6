"""Stale sensor data: kill the sensor_fusion process; the controller must report the stale pose
on /diagnostics and hold (the PPCA positions in joint_states stay put)."""
import os
import signal
import sys
import time

import rclpy
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from diagnostic_msgs.msg import DiagnosticArray

NS = "/planar_3dof"
from peer_common import node, spin, fail, wait_for  # noqa: E402
poses, joints, diags = [], [], []
node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append(m.pose.position.x), qos_profile_sensor_data)
node.create_subscription(JointState, NS + "/joint_states", lambda m: joints.append((time.time(), list(m.position[:3]))), qos_profile_sensor_data)
node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diags.extend((time.time(), s.name, s.message) for s in m.status), 50)



wait_for(lambda: poses, 30, "pose")
spin(1.0)
t_kill = time.time()
os.kill(int(os.environ["FLEXSTAGE_FUSION_PID"]), signal.SIGKILL)
# The controller reports within its stale limit (25 periods); a loaded machine may deliver
# the status later, so wait up to 3 s for it (the delay is printed).
stale = []
end = time.time() + 3.0
while not stale and time.time() < end:
    spin(0.1)
    stale = [t for t, n, m in diags if "controller" in n and "stale" in m and t > t_kill]
spin(0.5)
if not stale:
    fail("controller did not report the stale pose within 3 s")
t_stale = stale[0] - t_kill
later = [p for t, p in joints if t > t_kill + 0.3]
if len(later) < 10:
    fail("joint_states stopped")
drift = max(max(abs(a - b) for a, b in zip(later[0], q)) for q in later)
if drift > 10e-9:
    fail(f"PPCA positions drifted {drift*1e9:.1f} nm while holding")
print(f"ok: stale pose reported {t_stale*1e3:.0f} ms after sensor_fusion died; PPCAs held within {drift*1e9:.2f} nm", flush=True)
print("peer: all checks passed")
