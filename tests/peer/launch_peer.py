"""After `launch::processes` brought the planar stage up (managed driver and controller
configured, the driver activated, then the controller): both report `active` through
lifecycle_msgs/GetState, and the loop drives the stage to a set-point within 50 nm.
"""
import math
import time

from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from lifecycle_msgs.srv import GetState

from peer_common import node, spin, fail, wait_for

NS = "/planar_3dof"
poses = []
node.create_subscription(PoseStamped, NS + "/pose",
                         lambda m: poses.append((time.time(), m.pose.position.x, m.pose.position.y)),
                         qos_profile_sensor_data)
for n in ["ppca_driver", "controller"]:
    c = node.create_client(GetState, f"{NS}/{n}/get_state")
    end = time.time() + 40
    label = None
    while time.time() < end and label != "active":
        if c.wait_for_service(timeout_sec=1.0):
            fut = c.call_async(GetState.Request())
            t0 = time.time()
            while not fut.done() and time.time() < t0 + 5:
                spin(0.01)
            label = fut.result().current_state.label if fut.done() else None
        spin(0.2)
    if label != "active":
        fail(f"{n} is {label!r} after the launcher's bring-up, expected 'active'")
print("ok: the launcher left ppca_driver and controller active", flush=True)
wait_for(lambda: poses, 20, "pose")
pub = node.create_publisher(PoseStamped, NS + "/setpoint", 10)
m = PoseStamped()
m.pose.position.x, m.pose.position.y, m.pose.orientation.w = -6e-6, 7e-6, 1.0
end, err = time.time() + 10, float("inf")
while time.time() < end and err > 50e-9:
    pub.publish(m)
    spin(0.5)
    sel = [p for p in poses if p[0] > time.time() - 0.3]
    if sel:
        err = math.hypot(sum(p[1] for p in sel) / len(sel) + 6e-6, sum(p[2] for p in sel) / len(sel) - 7e-6)
if err > 50e-9:
    fail(f"pose {err*1e9:.1f} nm from the set-point after 10 s")
print(f"ok: set-point (-6, 7) um reached within {err*1e9:.1f} nm", flush=True)
print("peer: all checks passed", flush=True)
