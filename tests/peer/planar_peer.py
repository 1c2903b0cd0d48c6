"""Real ROS 2 peer (rclpy + Fast DDS) against the flexstage planar node set.

Run by tests/ros_peer.rs with ROS_DOMAIN_ID set to a per-test domain and the node set already
launched as separate processes. Checks (issue 6): set-point → pose settles within 50 nm; graph
and topic types; parameter get/set changes behaviour; NaN and out-of-range set-points are
rejected with a reason on /diagnostics while the stage holds; killing the controller process
puts the driver into its safe state within 50 ms. Prints one line per check and exits non-zero
on the first failure.
"""
import math
import os
import signal
import subprocess
import sys
import time

import rclpy

import expected_graph
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import GetParameters, SetParameters
from rcl_interfaces.msg import Parameter, ParameterValue, ParameterType

NS = "/planar_3dof"
rclpy.init()
node = rclpy.create_node("flexstage_peer")
poses, diags = [], []
node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), m.pose.position.x, m.pose.position.y)), qos_profile_sensor_data)
node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diags.append((time.time(), m)), 50)
sp_pub = node.create_publisher(PoseStamped, NS + "/setpoint", 10)
logs = []
node.create_subscription(Log, "/rosout", lambda m: logs.append((m.name, m.level, m.msg)), 100)


def spin(seconds):
    end = time.time() + seconds
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.005)


def fail(msg):
    print("FAIL:", msg, flush=True)
    recent = [(s.name, s.message) for _, a in diags[-200:] for s in a.status if s.message != "running"]
    print("recent diagnostics:", recent[-12:], flush=True)
    print("poses received:", len(poses), "last at", poses[-1][0] - time.time() if poses else None, flush=True)
    rclpy.shutdown()
    sys.exit(1)


def ok(msg):
    print("ok:", msg, flush=True)


def send(x, y=0.0, yaw=0.0, raw=None):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    if raw is not None:
        m.pose.position.x = raw
    for _ in range(3):
        sp_pub.publish(m)
        spin(0.02)


def mean_pose(window):
    t_end = time.time()
    sel = [p for p in poses if p[0] > t_end - window]
    if not sel:
        fail("no /planar_3dof/pose received")
    return sum(p[1] for p in sel) / len(sel), sum(p[2] for p in sel) / len(sel)


# Wait for the node set (discovery + start-up calibration).
deadline = time.time() + 30
while not poses and time.time() < deadline:
    spin(0.1)
if not poses:
    fail("no pose within 30 s")
spin(1.0)

# 1. set-point → pose settles within 50 nm
send(10e-6, -5e-6)
spin(2.0)
x, y = mean_pose(0.5)
err = math.hypot(x - 10e-6, y + 5e-6)
if err > 50e-9:
    fail(f"pose ({x:.4e}, {y:.4e}) is {err*1e9:.1f} nm from the set-point (> 50 nm)")
ok(f"set-point (10, -5) um reached within {err*1e9:.2f} nm")

# 2. graph and topic types as the table in nodes/src/interface.rs (docs/nodes.md)
n_nodes, n_topics = expected_graph.check(node, NS, spin, fail)
ok(f"graph: {n_nodes} nodes and {n_topics} topics with the documented types")

# 3. parameters: get kp, set a bad value (refused with a reason), set a good one (behaviour changes)
get = node.create_client(GetParameters, NS + "/controller/get_parameters")
setp = node.create_client(SetParameters, NS + "/controller/set_parameters")
if not get.wait_for_service(timeout_sec=10) or not setp.wait_for_service(timeout_sec=10):
    fail("controller parameter services not available")


def call(client, req):
    fut = client.call_async(req)
    end = time.time() + 10
    while not fut.done() and time.time() < end:
        spin(0.01)
    if not fut.done():
        fail("parameter service did not answer")
    return fut.result()


r = call(get, GetParameters.Request(names=["kp", "ki"]))
if abs(r.values[0].double_value - 1.2) > 1e-12 or abs(r.values[1].double_value - 100.0) > 1e-12:
    fail(f"kp/ki are {r.values[0].double_value}/{r.values[1].double_value}, expected 1.2/100")


def set_double(name, v):
    p = Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v))
    return call(setp, SetParameters.Request(parameters=[p])).results[0]


res = set_double("ki", -5.0)
if res.successful or "ki" not in res.reason:
    fail(f"negative ki accepted or refused without a reason: {res}")
# Integral action off and no proportional action: a new set-point is no longer followed.
for name, v in [("kp", 0.0), ("ki", 0.0), ("kd", 0.0)]:
    res = set_double(name, v)
    if not res.successful:
        fail(f"setting {name} = {v} refused: {res.reason}")
send(-10e-6, 5e-6)
spin(1.0)
x, y = mean_pose(0.3)
if math.hypot(x + 10e-6, y - 5e-6) < 1e-6:
    fail("with all gains zero the stage still followed the new set-point")
for name, v in [("kp", 1.2), ("ki", 100.0), ("kd", 0.005)]:
    set_double(name, v)
spin(3.0)
x, y = mean_pose(0.5)
# Settling to 50 nm is check 1; here it is enough that tracking is back (it was > 1 um off).
if math.hypot(x + 10e-6, y - 5e-6) > 0.5e-6:
    fail(f"after restoring the gains the pose ({x:.4e}, {y:.4e}) does not track again")
ok("parameters: kp/ki read 1.2/100, ki<0 refused with a reason, zero gains stop tracking, restored gains track again")

# 5. NaN and out-of-range set-points: rejected, stage holds, diagnostics say why
diags.clear()
send(0.0, raw=float("nan"))
send(5e-3)
spin(0.5)
x2, y2 = mean_pose(0.3)
if math.hypot(x2 + 10e-6, y2 - 5e-6) > 50e-9:
    fail(f"stage moved after rejected set-points: ({x2:.4e}, {y2:.4e})")
texts = [s.message for _, a in diags for s in a.status]
if not any("non-finite" in t for t in texts) or not any("outside the workspace" in t for t in texts):
    fail(f"diagnostics do not explain the rejections: {texts[-10:]}")
if not any("non-finite" in m and "controller" in n for n, lvl, m in logs):
    fail(f"the rejection is not on /rosout: {logs[-5:]}")
ok("NaN and 5 mm set-points rejected with reasons (on /diagnostics and /rosout); stage held")

# trajectory node: start a sine scan at run time through its `enabled` parameter
tset = node.create_client(SetParameters, NS + "/trajectory/set_parameters")
tget = node.create_client(GetParameters, NS + "/trajectory/get_parameters")
if not tset.wait_for_service(timeout_sec=10):
    fail("trajectory parameter services not available")


def tparam(name, value):
    if isinstance(value, bool):
        v = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    elif isinstance(value, str):
        v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    else:
        v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(value))
    r = call(tset, SetParameters.Request(parameters=[Parameter(name=name, value=v)])).results[0]
    if not r.successful:
        fail(f"trajectory {name}={value} refused: {r.reason}")


for name, value in [("program.kind", "sine"), ("program.amplitude", 5e-6), ("program.frequency_hz", 2.0), ("program.periods", 2.0), ("program.approach_s", 0.0)]:
    tparam(name, value)
poses.clear()
tparam("enabled", True)
spin(1.6)
xs = [p[1] for p in poses]
lo, hi = min(xs), max(xs)
if not (hi > 4.0e-6 and lo < -4.0e-6):
    fail(f"sine scan of ±5 um about x = 0 not seen in pose x: [{lo:.3e}, {hi:.3e}]")
r = call(tget, GetParameters.Request(names=["enabled"]))
if r.values[0].bool_value:
    fail("trajectory still enabled after its program finished")
ok(f"trajectory: sine scan started by parameter, pose x spanned [{lo*1e6:.2f}, {hi*1e6:.2f}] um, enabled reset at the end")

# 4. kill the controller process: driver safe state within 50 ms
pid = int(os.environ["FLEXSTAGE_CONTROLLER_PID"])
diags.clear()
t_kill = time.time()
os.kill(pid, signal.SIGKILL)
deadline = t_kill + 2.0
seen = None
while time.time() < deadline and seen is None:
    spin(0.002)
    for t, a in diags:
        if any("watchdog" in s.message for s in a.status):
            seen = t
            break
if seen is None:
    fail("no watchdog diagnostic after killing the controller")
latency = seen - t_kill
if latency > 0.05:
    fail(f"safe state reported after {latency*1e3:.1f} ms (> 50 ms)")
ok(f"controller killed: driver safe state on /diagnostics after {latency*1e3:.1f} ms")
rclpy.shutdown()
print("peer: all checks passed")
