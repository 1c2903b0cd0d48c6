"""What the limits peers share (tests/peer/limits_peer.py for the planar stage,
tests/peer/limits_peer_stage.py for the others): a node that follows a stage controller's
refusal totals on /diagnostics and its per-axis `on_target` status, publishes set-points, sets
parameters through the controller's service, records every failed check and ends the run; and
the conversion between a pose and a stage's task axes."""
import math
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterValue, ParameterType
from rcl_interfaces.srv import SetParameters


def pose_axes(axes, p):
    """The values of the task `axes` (names as on `on_target`) of geometry_msgs/Pose `p`."""
    q, o = p.orientation, p.position
    roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    all_ = {"x": o.x, "y": o.y, "z": o.z, "theta_x": roll, "theta_y": pitch, "theta_z": yaw,
            "roll": roll, "pitch": pitch, "yaw": yaw}
    return [all_[a] for a in axes]


def axes_pose(axes, v):
    """A PoseStamped with the task `axes` at values `v` (the others zero)."""
    m = PoseStamped()
    d = dict(zip(axes, v))
    m.pose.position.x, m.pose.position.y, m.pose.position.z = d.get("x", 0.0), d.get("y", 0.0), d.get("z", 0.0)
    r = d.get("theta_x", d.get("roll", 0.0))
    p, y = d.get("theta_y", d.get("pitch", 0.0)), d.get("theta_z", d.get("yaw", 0.0))
    cr, sr, cp, sp, cy, sy = math.cos(r / 2), math.sin(r / 2), math.cos(p / 2), math.sin(p / 2), math.cos(y / 2), math.sin(y / 2)
    m.pose.orientation.w = cr * cp * cy + sr * sp * sy
    m.pose.orientation.x = sr * cp * cy - cr * sp * sy
    m.pose.orientation.y = cr * sp * cy + sr * cp * sy
    m.pose.orientation.z = cr * cp * sy - sr * sp * cy
    return m


def level(status):
    """A DiagnosticStatus' level as an int (rclpy gives the `byte` field as bytes)."""
    lv = status.level
    return lv[0] if isinstance(lv, (bytes, bytearray)) else int(lv)


def fmt(v):
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


class LimitsPeer:
    def __init__(self, ns, name):
        rclpy.init()
        self.ns = ns
        self.node = rclpy.create_node(name)
        self.refusals, self.status, self.failed, self.trips = [], {}, [], []
        self.sp_pub = self.node.create_publisher(PoseStamped, ns + "/setpoint", 10)
        self.setp = self.node.create_client(SetParameters, ns + "/controller/set_parameters")
        self.clients = {"controller": self.setp}
        self.t0 = time.time()

    def follow(self):
        """Subscribe to /diagnostics and `on_target`. Called after the script's own
        subscriptions: rclpy serves ready subscriptions in creation order, and the script's
        deep sensor queues must not wait behind a diagnostics flood."""
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 1000)
        self.node.create_subscription(DiagnosticArray, self.ns + "/on_target", self._on_status, 10)

    def _on_diag(self, a):
        for s in a.status:
            if s.name == self.ns + "/controller" and s.message.startswith("refused"):
                self.refusals.append({kv.key: kv.value for kv in s.values})
            elif s.name == self.ns + "/controller" and "guard tripped" in s.message:
                self.trips.append((time.time(), s.message))

    def _on_status(self, a):
        for s in a.status:
            self.status[s.name.rsplit("/", 1)[1]] = {kv.key: kv.value for kv in s.values}

    def spin(self, seconds):
        end = time.time() + seconds
        while time.time() < end:
            rclpy.spin_once(self.node, timeout_sec=0.002)

    def check(self, ok, what):
        print(("ok: " if ok else "FAIL: ") + what, flush=True)
        if not ok:
            self.failed.append(what)

    def set_double(self, name, v):
        """The SetParameters result of the controller's `name` = `v`, or None (recorded as
        failed) if no answer."""
        return self.set_param(name, v)

    def set_param(self, name, v, node="controller"):
        """The SetParameters result of `name` = `v` (a double, or a double array for a list)
        on the stage's `node`, or None (recorded as failed) if no answer."""
        if node not in self.clients:
            self.clients[node] = self.node.create_client(SetParameters, f"{self.ns}/{node}/set_parameters")
        client = self.clients[node]
        if not client.wait_for_service(timeout_sec=10):
            self.check(False, f"set {node} {name}: no parameter service")
            return None
        if isinstance(v, list):
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)
        else:
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
        fut = client.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
        end = time.time() + 10
        while not fut.done() and time.time() < end:
            self.spin(0.01)
        if not fut.done():
            self.check(False, f"set {node} {name}: no answer")
            return None
        return fut.result().results[0]

    def refused(self, kind):
        """The controller's running total of refusals of `kind` (last report)."""
        return int(self.refusals[-1].get("refused_" + kind, 0)) if self.refusals else 0

    def move_and_wait(self, msg, want, timeout):
        """docs/limits.md's pattern: publish `msg`, then wait until every axis of `want`
        ({axis: target}) reports on target *for this target*. Seconds taken, or None."""
        t0 = time.time()
        self.sp_pub.publish(msg)
        while time.time() - t0 < timeout:
            self.spin(0.005)
            if all(a in self.status and abs(float(self.status[a]["target"]) - v) < 1e-12
                   and self.status[a]["on_target"] == "true" for a, v in want.items()):
                return time.time() - t0
        return None

    def finish(self):
        print(f"peer ran {time.time() - self.t0:.1f} s", flush=True)
        rclpy.shutdown()
        if self.failed:
            print(f"{len(self.failed)} checks failed", flush=True)
            sys.exit(1)
        print("peer: all checks passed")
