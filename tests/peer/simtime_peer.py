"""use_sim_time: stage_sim owns /clock (rosgraph_msgs/Clock) at real_time_factor FLEXSTAGE_RTF (0.5 = slower,
2.0 = faster than real time); the other nodes follow it. Checks the /clock type and rate as a ROS 2 peer sees them, that pose stamps are
simulated time, and that the loop still settles a set-point within 50 nm."""
import math
import os
import sys
import time

import rclpy
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock

NS = "/planar_3dof"
RTF = float(os.environ.get("FLEXSTAGE_RTF", "0.5"))
# In lockstep, real_time_factor is a cap: the achieved factor may be lower on a loaded machine.
RTF_MIN = float(os.environ.get("FLEXSTAGE_RTF_MIN", str(0.8 * RTF)))
from peer_common import node, spin, fail, wait_for  # noqa: E402
clocks, poses = [], []
node.create_subscription(Clock, "/clock", lambda m: clocks.append((time.time(), m.clock.sec + m.clock.nanosec * 1e-9)), 100)
node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.pose.position.x)), qos_profile_sensor_data)
sp = node.create_publisher(PoseStamped, NS + "/setpoint", 10)



wait_for(lambda: poses, 30, "pose under use_sim_time")
types = dict(node.get_topic_names_and_types())
if "rosgraph_msgs/msg/Clock" not in types.get("/clock", []):
    fail(f"/clock types {types.get('/clock')}")
clocks.clear()
spin(2.0)
(w0, s0), (w1, s1) = clocks[0], clocks[-1]
rtf = (s1 - s0) / (w1 - w0)
if not RTF_MIN < rtf < 1.1 * RTF:
    fail(f"/clock advanced {s1 - s0:.3f} s in {w1 - w0:.3f} s wall: factor {rtf:.2f}, expected {RTF_MIN}..{RTF}")
if abs(poses[-1][0] - s1) > 0.2:
    fail(f"pose stamp {poses[-1][0]:.3f} s is not simulated time (/clock {s1:.3f} s)")
m = PoseStamped()
m.pose.position.x, m.pose.orientation.w = 8e-6, 1.0
for _ in range(3):
    sp.publish(m)
    spin(0.02)
spin(4.0 / min(rtf, 1.0))
last = [p[1] for p in poses[-400:]]
err = abs(sum(last) / len(last) - 8e-6)
if err > 50e-9:
    fail(f"under sim time the pose is {err*1e9:.1f} nm from the set-point")
print(f"ok: /clock rosgraph_msgs/Clock at {rtf:.2f}x real time; pose stamped with simulated time; set-point within {err*1e9:.2f} nm", flush=True)
print("peer: all checks passed")
