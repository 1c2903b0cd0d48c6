"""Helpers of the tripod and hexapod rclpy peers: pose and diagnostics recording, set-points,
graph check, killing a node and timing its driver's watchdog."""
import math
import os
import signal
import time

from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from diagnostic_msgs.msg import DiagnosticArray

import expected_graph
from peer_common import node, spin, fail, wait_for  # noqa: F401


def urdf_movable_joints(stage):
    """The non-fixed joints of urdf/<stage>.urdf (read here, not through the stage code)."""
    import os
    import xml.etree.ElementTree as ET
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "urdf", f"{stage}.urdf")
    root = ET.parse(path).getroot()
    return {j.get("name") for j in root.iter("joint") if j.get("type") != "fixed"}


def rpy(q):
    """Roll, pitch, yaw of a quaternion (REP 103, fixed axes)."""
    roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    return roll, pitch, yaw


class Stage:
    def __init__(self, ns):
        self.ns = ns
        self.poses, self.diags, self.joints = [], [], []
        node.create_subscription(PoseStamped, ns + "/pose", self._pose, qos_profile_sensor_data)
        node.create_subscription(JointState, ns + "/joint_states",
                                 lambda m: self.joints.append((time.time(), dict(zip(m.name, m.position)))),
                                 qos_profile_sensor_data)
        node.create_subscription(DiagnosticArray, "/diagnostics",
                                 lambda m: self.diags.extend((time.time(), s.name, s.message) for s in m.status), 50)
        self.sp = node.create_publisher(PoseStamped, ns + "/setpoint", 10)

    def _pose(self, m):
        p = m.pose.position
        self.poses.append((time.time(), [p.x, p.y, p.z, *rpy(m.pose.orientation)]))

    def fail(self, msg):
        recent = [(n, t) for _, n, t in self.diags if t != "running"]
        fail(msg, f"recent diagnostics: {recent[-10:]}")

    def send(self, v=None, raw_x=None):
        """Set-point v = [x, y, z, roll, pitch, yaw]; raw_x overrides position.x (NaN tests)."""
        v = v or [0.0] * 6
        m = PoseStamped()
        m.header.frame_id = "peer"
        m.pose.position.x, m.pose.position.y, m.pose.position.z = v[0], v[1], v[2]
        r, p, y = v[3] / 2, v[4] / 2, v[5] / 2
        m.pose.orientation.w = math.cos(r) * math.cos(p) * math.cos(y) + math.sin(r) * math.sin(p) * math.sin(y)
        m.pose.orientation.x = math.sin(r) * math.cos(p) * math.cos(y) - math.cos(r) * math.sin(p) * math.sin(y)
        m.pose.orientation.y = math.cos(r) * math.sin(p) * math.cos(y) + math.sin(r) * math.cos(p) * math.sin(y)
        m.pose.orientation.z = math.cos(r) * math.cos(p) * math.sin(y) - math.sin(r) * math.sin(p) * math.cos(y)
        if raw_x is not None:
            m.pose.position.x = raw_x
        for _ in range(3):
            self.sp.publish(m)
            spin(0.02)

    def mean_pose(self, window):
        now = time.time()
        sel = [p for t, p in self.poses if t > now - window]
        if len(sel) < 10:
            self.fail(f"only {len(sel)} poses on {self.ns}/pose in the last {window} s")
        return [sum(p[i] for p in sel) / len(sel) for i in range(6)]

    def check_graph(self):
        """Nodes and topic types of the table in nodes/src/interface.rs (docs/nodes.md)."""
        return expected_graph.check(node, self.ns, spin, self.fail)

    def check_rejections(self, out_of_range, tol_m, lever_m):
        """NaN and `out_of_range` set-points: refused with reasons, the pose stays (within
        `tol_m`, rotations times `lever_m`)."""
        before = self.mean_pose(0.5)
        t0 = time.time()
        self.send(raw_x=float("nan"))
        self.send(out_of_range)
        spin(1.5)
        after = self.mean_pose(0.5)
        moved = max(max(abs(a - b) for a, b in zip(before[:3], after[:3])),
                    lever_m * max(abs(a - b) for a, b in zip(before[3:], after[3:])))
        if moved > tol_m:
            self.fail(f"stage moved {moved*1e9:.1f} nm after rejected set-points")
        texts = [m for t, n, m in self.diags if t > t0 and n == self.ns + "/controller"]
        if not any("non-finite" in m for m in texts) or not any("outside the workspace" in m for m in texts):
            self.fail(f"rejections not explained on /diagnostics: {texts[-5:]}")
        return moved

    def kill_and_time_watchdog(self, pid, driver):
        t_kill = time.time()
        os.kill(pid, signal.SIGKILL)
        seen = None
        end = t_kill + 2.0
        while time.time() < end and seen is None:
            spin(0.002)
            hits = [t for t, n, m in self.diags if t > t_kill and n == self.ns + "/" + driver and "watchdog" in m]
            seen = hits[0] if hits else None
        if seen is None:
            self.fail(f"no watchdog diagnostic from {driver} after killing the controller")
        return t_kill, seen - t_kill
