"""Hostile input against the planar node set (issue 16's "Why"): the stage must never leave its
limits, every refusal must be counted on /diagnostics, and the "move and wait until on target"
pattern (docs/limits.md) must work.

Run by nodes/tests/limits_peer.rs with the node set already launched. Each case prints its
figures; the script records every failed check and exits non-zero at the end (so one run gives
all the figures, before and after a change).
"""
import math
import random
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from flexstage_msgs.msg import SensorReadings

from limits_common import LimitsPeer

NS = "/planar_3dof"
MAX_R, MAX_TH = 90e-6, 3.0e-3           # the params file's hard limits
P = LimitsPeer(NS, "flexstage_limits_peer")
node, status, spin, check, set_double, refused = P.node, P.status, P.spin, P.check, P.set_double, P.refused
sp_pub, setp = P.sp_pub, P.setp
poses, sensors = [], []


def on_pose(m):
    q = m.pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    poses.append((time.time(), m.pose.position.x, m.pose.position.y, yaw))


node.create_subscription(PoseStamped, NS + "/pose", on_pose, qos_profile_sensor_data)
# Readings are kept by their header stamp (ROS time of stage_sim), with a deep queue: a gap
# is then one in what stage_sim published, not in how often this script spins. The flood
# below spins little; on a loaded machine it lasts 4-8 s (1240 readings/s), so the queue holds
# 16 s.
SENSORS_QOS = QoSProfile(depth=20000, reliability=ReliabilityPolicy.BEST_EFFORT)
node.create_subscription(SensorReadings, NS + "/sensors", lambda m: sensors.append((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, list(m.value))), SENSORS_QOS)
P.follow()


def pose_msg(x, y, yaw):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return m


def send(x, y=0.0, yaw=0.0):
    sp_pub.publish(pose_msg(x, y, yaw))
    spin(0.05)


def excursion(since):
    """Largest |xy| [m] and |θ| [rad] of the pose, and the probes' min/max [m], since `since`."""
    sel = [p for p in poses if p[0] >= since]
    r = max((math.hypot(p[1], p[2]) for p in sel), default=float("nan"))
    th = max((abs(p[3]) for p in sel), default=float("nan"))
    return r, th, len(sel)


def probes_in_range(n_from):
    """No probe flagged out of range (a flagged reading is ±inf) and no gap > 0.1 s in the
    readings (stage_sim used to stop publishing when a probe left its range)."""
    sel = sensors[n_from:]
    finite = all(math.isfinite(v) for _, vals in sel for v in vals)
    gap = max((b[0] - a[0] for a, b in zip(sel, sel[1:])), default=float("inf"))
    return finite and gap < 0.1, len(sel)


def move_and_wait(x, y, yaw, timeout):
    return P.move_and_wait(pose_msg(x, y, yaw), {"x": x, "y": y, "theta_z": yaw}, timeout)


deadline = time.time() + 30
while not poses and time.time() < deadline:
    spin(0.1)
if not poses:
    print("FAIL: no pose within 30 s", flush=True)
    sys.exit(1)
if not setp.wait_for_service(timeout_sec=10):
    print("FAIL: controller parameter services not available", flush=True)
    sys.exit(1)
wait_end = time.time() + 10
while len(status) < 3 and time.time() < wait_end:
    spin(0.05)
spin(1.0)
P.t0 = time.time()

# move and wait until on target
t_on = move_and_wait(20e-6, -10e-6, 0.0, 3.0)
x = [p[1] for p in poses[-50:]]
check(t_on is not None, f"move (20, -10) um and wait: on target after {t_on if t_on is None else round(t_on, 3)} s")
if t_on is not None:
    err = math.hypot(sum(p[1] for p in poses[-20:]) / 20 - 20e-6, sum(p[2] for p in poses[-20:]) / 20 + 10e-6)
    check(err < 0.3e-6, f"on target: pose within {err*1e9:.0f} nm of the target (window 200 nm)")

# kp = 1e9, ki = 1e9, max_offset_m = 1.0 live
for name, v, word in [("kp", 1e9, "unstable"), ("ki", 1e9, "unstable"), ("max_offset_m", 1.0, "may not exceed")]:
    t0, n0 = time.time(), len(sensors)
    r = set_double(name, v)
    spin(1.5)
    rmax, thmax, _ = excursion(t0)
    inr, nvals = probes_in_range(n0)
    ok = r is not None and not r.successful and word in r.reason
    check(ok, f"{name} = {v:g} live: refused ({r.reason[:90] if r else None}...)")
    check(rmax <= MAX_R and inr, f"{name} = {v:g}: pose r max {rmax*1e6:.2f} um (limit 90), probes in range {inr} ({nvals} readings)")
send(5e-3)
spin(0.3)
check(refused("workspace") >= 1, f"5 mm set-point after max_offset_m = 1.0: refused (workspace refusals {refused('workspace')})")

# the unreachable 63, 63 um, 2.9 mrad set-point
t0 = time.time()
n_unreach = refused("unreachable")
send(63e-6, 63e-6, 2.9e-3)
spin(1.5)
rmax, thmax, _ = excursion(t0)
check(refused("unreachable") == n_unreach + 1, f"(63, 63) um, 2.9 mrad: refused as unreachable ({refused('unreachable') - n_unreach})")
check(rmax <= MAX_R and thmax <= MAX_TH, f"(63, 63) um, 2.9 mrad: pose r max {rmax*1e6:.2f} um, |theta| max {thmax*1e3:.3f} mrad")

# 10 000 set-points at 11 kHz, random inside the radius guard
random.seed(16)
t0, n0 = time.time(), len(sensors)
before = sum(int(v) for k, v in (P.refusals[-1] if P.refusals else {}).items() if k.startswith("refused_") and k not in ("refused_total", "refused_since_last_report", "refused_parameter"))
n = 10000
start = time.perf_counter()
for i in range(n):
    r, a = MAX_R * math.sqrt(random.random()), random.uniform(-math.pi, math.pi)
    sp_pub.publish(pose_msg(r * math.cos(a), r * math.sin(a), random.uniform(-MAX_TH, MAX_TH)))
    while time.perf_counter() < start + (i + 1) / 11000.0:
        pass
    if i % 200 == 0:
        for _ in range(10):
            rclpy.spin_once(node, timeout_sec=0)
rate = n / (time.perf_counter() - start)
spin(2.0)
rmax, thmax, npose = excursion(t0)
inr, nvals = probes_in_range(n0)
check(rmax <= MAX_R and thmax <= MAX_TH and inr, f"10000 set-points at {rate/1e3:.1f} kHz: pose r max {rmax*1e6:.2f} um (limit 90), |theta| max {thmax*1e3:.3f} mrad, probes in range {inr}")

# 1000 NaN set-points sent fast: every one counted
n_nan = refused("non_finite")
m = pose_msg(0.0, 0.0, 0.0)
m.pose.position.x = float("nan")
start = time.perf_counter()
for i in range(1000):
    sp_pub.publish(m)
rate = 1000 / (time.perf_counter() - start)
spin(1.5)
got = refused("non_finite") - n_nan
check(got == 1000, f"1000 NaN set-points at {rate/1e3:.0f} kHz: {got} refusals counted on /diagnostics")
check(refused("parameter") >= 3, f"parameter refusals on /diagnostics: {refused('parameter')} (3 sent)")

# back to work after all that: the stage still moves and settles
t_on = move_and_wait(-10e-6, 5e-6, 0.0, 3.0)
check(t_on is not None, f"after the hostile cases: move (-10, 5) um on target after {t_on if t_on is None else round(t_on, 3)} s")

P.finish()
