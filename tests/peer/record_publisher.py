"""A real rclpy publisher for the recorder tests: once the recorder's readers have matched,
publish N PoseStamped on <ns>/setpoint and N JointState on <ns>/joint_states whose values are
a known function of the index i (record_read.py checks them). Args: ns N rate_hz [forever]."""
import json
import sys
import time

from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from peer_common import node, spin, wait_for

ns, n, rate = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
forever = len(sys.argv) > 4 and sys.argv[4] == "forever"
sp = node.create_publisher(PoseStamped, f"{ns}/setpoint", 10)
js = node.create_publisher(JointState, f"{ns}/joint_states", 10)
wait_for(lambda: sp.get_subscription_count() > 0 and js.get_subscription_count() > 0, 30, "recorder subscription")
spin(0.5)  # let the matching settle on both sides


def pose(i):
    m = PoseStamped()
    m.header.stamp.sec = i
    m.header.stamp.nanosec = 1000 * i
    m.header.frame_id = "home"
    m.pose.position.x = i * 1e-6
    m.pose.position.y = -i * 2e-7
    m.pose.orientation.w = 1.0
    return m


def joints(i):
    m = JointState()
    m.header.stamp.sec = i
    m.name = ["j1", "j2"]
    m.position = [0.5 * i, -1.0 * i]
    m.velocity = [0.25 * i]
    return m


i = 0
t0 = time.time()
while i < n or forever:
    sp.publish(pose(i))
    js.publish(joints(i))
    i += 1
    print(i, flush=True) if forever and i % 100 == 0 else None
    while time.time() < t0 + i / rate:
        time.sleep(0.0005)
spin(1.0)  # reliable writer: let the last samples be acknowledged
print(json.dumps({"published": i}), flush=True)
