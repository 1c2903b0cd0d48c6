"""A sensor pushed out of its measuring range from a real ROS 2 peer (issue 16 part 1: "a probe
out of range gives a flagged reading, a safe hold and recovery when back in range"), for the
hexapod (probes) and the tripod (accelerometers). stage_sim runs with a narrowed range (set by
nodes/tests/limits_peer_stages.rs); a set-point the stage can reach but the narrowed sensor
cannot follow takes a sensor out. Then: flagged readings (±inf) on `sensors`; the controller's
guard trips to the safe state (an ERROR on /diagnostics, the pose back at home or rest); the
readings valid again; the actuator commands inside their limits throughout; and the next
accepted set-point re-arms the stage, which moves to it and settles on target.

FLEXSTAGE_STAGE names the stage. Every failed check is recorded; exit non-zero at the end.
"""
import math
import os
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from diagnostic_msgs.msg import DiagnosticArray
from flexstage_msgs.msg import ActuatorCommand, SensorReadings

from geometry_msgs.msg import PoseStamped

from limits_common import LimitsPeer, axes_pose, fmt, level, pose_axes

# Per stage: axes, which `sensors` values are the ones narrowed (slice), the set-point that
# takes one out, the move afterwards (inside the narrowed range), the actuator command limits
# (the leg strokes 0 … 250 bar = 0 … 22.97 µm, docs/limits.md; the APAs' −20 … 150 V), the
# largest |axis| the pose may be from the safe state's once recovered, and the move timeout.
STAGES = {
    # The probes' range is narrowed to just above the home readings (limits_peer_stages.rs):
    # a 4 µm lift is inside the box, the set-point margin and the legs' strokes, but beyond it.
    "hexapod_6dof": dict(
        axes=["x", "y", "z", "roll", "pitch", "yaw"], flagged=slice(6, 12),
        edge=[0.0, 0.0, 4e-6, 0.0, 0.0, 0.0], after=[-1e-6, 1e-6, -1e-6, 0.0, 5e-6, 0.0],
        command=(0.0, 22.97e-6), home_within=[0.5e-6] * 3 + [5e-6] * 3, timeout=10.0,
    ),
    # The accelerometers' range (0.6 m/s², limits_peer_stages.rs) is narrowed under the peak
    # acceleration of a 40 µm move; the move after the re-arm is 0.5 µm. At rest (0 V) the
    # APAs' hysteresis leaves a remanent lift of a few % of the last move.
    "tripod_3axis": dict(
        axes=["z", "theta_x", "theta_y"], flagged=slice(3, 6),
        edge=[40e-6, 0.0, 0.0], after=[0.5e-6, 0.0, 0.0],
        command=(-20.0, 150.0), home_within=[5e-6, 20e-6, 20e-6], timeout=3.0, quiet=0.25,
    ),
}
STAGE = os.environ["FLEXSTAGE_STAGE"]
C = STAGES[STAGE]
NS = "/" + STAGE
AXES = C["axes"]
P = LimitsPeer(NS, "flexstage_limits_range_peer")
spin, check = P.spin, P.check
poses, readings, commands, errors = [], [], [], []
# The same readings by stage_sim's stamp (ROS time: the system clock, as the peer's own).
stamped = []


def on_sensors(m):
    v = list(m.value)[C["flagged"]]
    readings.append((time.time(), v))
    stamped.append((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, v))


sim_spans = []


def on_diag(a):
    for s in a.status:
        if s.name == NS + "/controller" and level(s) == 2:
            errors.append((time.time(), s.message))
        elif s.name == NS + "/stage_sim" and ("out of range" in s.message or "back in range" in s.message):
            sim_spans.append((time.time(), s.message))


# A deep best-effort queue: the peer takes the 1 kHz stream late on a loaded machine, and a
# keep-last-5 queue would drop the few flagged samples before it reads them.
DEEP = QoSProfile(depth=2000, reliability=ReliabilityPolicy.BEST_EFFORT)
P.node.create_subscription(SensorReadings, NS + "/sensors", on_sensors, DEEP)
P.node.create_subscription(ActuatorCommand, NS + "/actuator_command", lambda m: commands.append((time.time(), list(m.setpoint))), 100)
P.node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), pose_axes(AXES, m.pose))), qos_profile_sensor_data)
P.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 1000)
P.follow()


def since(xs, t0):
    return [v for t, v in xs if t >= t0]


deadline = time.time() + 30
while not (poses and readings) and time.time() < deadline:
    spin(0.1)
if not poses or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no pose or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
spin(2.0)
P.t0 = t0 = time.time()
before = since(readings, t0 - 1.0)
check(before and all(math.isfinite(x) for v in before for x in v),
      f"{STAGE}: at the safe state's pose every narrowed reading is finite ({len(before)} samples)")

# Take a sensor out; the trip is expected within a second of the first flagged sample.
P.sp_pub.publish(axes_pose(AXES, C["edge"]))
end = time.time() + 5.0
while time.time() < end and not errors:
    spin(0.01)
spin(0.05)
flagged = [(t, v) for t, v in readings if t >= t0 and any(math.isinf(x) for x in v)]
t_flag = flagged[0][0] if flagged else None
# The flagged readings as stage_sim reports the span's start on /diagnostics (reliable: the
# best-effort `sensors` stream may lose the few samples before the trip ends the move).
starts = [m for t, m in sim_spans if t >= t0 and "out of range" in m]
check(bool(starts) and "inf" in starts[0], f"set-point {fmt(C['edge'])}: stage_sim reports flagged (±inf) readings: {starts[0][:120] if starts else None}")
print(f"figure: {len(flagged)} flagged (±inf) samples on sensors seen by the peer, first {flagged[0][1] if flagged else None}", flush=True)
peak = max((abs(x) for t, v in readings if t0 <= t <= (t_flag or time.time()) for x in v if math.isfinite(x)), default=float("nan"))
print(f"figure: peak |reading| before the first flag {peak:.4g} (narrowed sensors)", flush=True)
trip = [(t, m) for t, m in errors if "not measurable" in m]
check(bool(trip), f"controller ERROR on /diagnostics: {trip[0][1][:140] if trip else errors[:1]}")
if trip and t_flag:
    print(f"figure: trip {trip[0][0] - t_flag:.3f} s after the first flagged sample seen by the peer", flush=True)

# Safe state: readings valid again, the pose back near the safe state's (home / rest).
end = time.time() + C["timeout"]
t_valid = None
while time.time() < end:
    spin(0.05)
    last = since(readings, time.time() - 0.5)
    pose_now = since(poses, time.time() - 0.2)
    if last and all(math.isfinite(x) for v in last for x in v) and pose_now and all(
            math.isfinite(x) and abs(x) <= w for v in pose_now for x, w in zip(v, C["home_within"])):
        t_valid = time.time()
        break
check(t_valid is not None, f"safe state: readings valid again and the pose within {fmt(C['home_within'])} of it after {None if t_valid is None else round(t_valid - t0, 2)} s (last pose {fmt(poses[-1][1])})")
n_flag_total = sum(1 for t, v in readings if t >= t0 and any(math.isinf(x) for x in v))
spans = [m for t, m in sim_spans if t >= t0]
check(any("out of range" in m for m in spans) and any("back in range after" in m for m in spans),
      f"stage_sim on /diagnostics: the flagged span's start and end ({[m[:90] for m in spans[:2]]})")
print(f"figure: {n_flag_total} flagged samples seen by the peer in all", flush=True)

# Quiet before the re-arm (`quiet`: that fraction of the narrowed range FLEXSTAGE_SENSOR_RANGE
# the Rust side sets): the trip's jump to the rest command rings the plate's z mode, damped by
# the R_e shunt alone (Table 1's real parts, -7 … -9 1/s), for a few tenths of a second, and a
# peer starved by the node set's real-time loops receives samples late from its deep queue.
# So samples are judged by stage_sim's stamps: QUIET_N quiet ones stamped after the trip
# report arrived, and "during the move" is what is stamped after the set-point was sent.
QUIET_N = 300
t_trip = trip[0][0] if trip else t0
if C.get("quiet"):
    level_quiet = C["quiet"] * float(os.environ["FLEXSTAGE_SENSOR_RANGE"])
    end = time.time() + C["timeout"]
    quiet = False
    while time.time() < end and not quiet:
        spin(0.05)
        tail = [v for ts, v in stamped if ts >= t_trip][-QUIET_N:]
        quiet = len(tail) == QUIET_N and all(math.isfinite(x) and abs(x) < level_quiet for v in tail for x in v)
    check(quiet, f"the trip's ring decayed: {QUIET_N} readings stamped after the trip under {level_quiet:.3g} within {C['timeout']} s")

# Re-arm: a new accepted set-point, inside the narrowed range, is reached and settled.
n_move = len(readings)
t_move = time.time()
t_on = P.move_and_wait(axes_pose(AXES, C["after"]), dict(zip(AXES, C["after"])), C["timeout"])
check(t_on is not None, f"re-armed by {fmt(C['after'])}: on target after {t_on if t_on is None else round(t_on, 3)} s")
spin(0.2)
if C.get("quiet"):
    # Until the peer has caught up with its queue: samples stamped 0.3 s after the set-point.
    end = time.time() + C["timeout"]
    while time.time() < end and not (stamped and stamped[-1][0] >= t_move + 0.3):
        spin(0.05)
    print(f"figure: receive time - stamp of the last sample {readings[-1][0] - stamped[-1][0]:.3f} s", flush=True)
    late = [v for ts, v in stamped if ts >= t_move]
else:
    late = [v for t, v in readings[n_move:]]
peak = max((abs(x) for v in late for x in v if math.isfinite(x)), default=float("nan"))
check(late and all(math.isfinite(x) for v in late for x in v), f"no flagged reading during the move after re-arming ({len(late)} samples, peak |reading| {peak:.4g})")

lo, hi = C["command"]
cmds = since(commands, t0)
c_lo = min((x for v in cmds for x in v), default=float("nan"))
c_hi = max((x for v in cmds for x in v), default=float("nan"))
check(cmds and lo <= c_lo and c_hi <= hi, f"actuator commands over the run: {c_lo:.4g} … {c_hi:.4g} (limits {lo:g} … {hi:g}, {len(cmds)} messages)")
P.finish()
