"""The planar controller's data recorder from a real ROS 2 peer (issue 17 part 4).

Run by nodes/tests/recorder_peer.rs with the planar node set and the trajectory node launched.
1. Step trigger: every recordable signal, N = 620 points, 124 before the trigger, trigger on a
   step of setpoint_x >= 1 um; the peer sends a 5 um set-point step on x and asks for a dump by
   setting recorder.dump_path. The CSV must hold N rows with named, unit-tagged columns, the
   124 pre-trigger rows at set-point 0 and the rest at 5 um exactly, the trigger time of its
   comment line on row 124, rows one servo period apart.
2. Wave trigger: the trajectory node's 2 Hz, 2 um sine (one cycle); the record must start
   (row 62 of 62 pre-trigger rows) within a few servo periods of the wave's cycle_start event,
   the pre-trigger rows hold the old 5 um set-point and the rest follow the sine.
   The same record is then dumped by the ~/recorder/dump service (std_srvs/Trigger) and as a
   rosbag2 bag (a dump path that is not .csv), read back with the rosbags reader: one
   sensors, actuator_command and pose message per row, the values of the CSV; a dump service
   call onto the existing bag is refused by name.
3. Threshold trigger: the pose x crossing 2.5 um upwards during a step lands between rows
   PRE - 1 and PRE.
4. A bad signal name is refused by the parameter service naming recorder.signals.
The dump paths are in FLEXSTAGE_DUMP_DIR (the Rust test then runs `flexstage discover` on
the step dump).
"""
import csv
import math
import os
import re

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from std_srvs.srv import Trigger

from peer_common import fail, node, spin, wait_for

NS = "/planar_3dof"
RATE = 1240.0
DIR = os.environ["FLEXSTAGE_DUMP_DIR"]
SIGNALS = [f"{g}_{a}" for g in ("setpoint", "reference", "pose", "error", "command")
           for a in ("x", "y", "theta")] + [f"ppca_{i}" for i in (1, 2, 3)] + \
          [f"probe_{i}" for i in (1, 2, 3)]
events = []   # wave cycle_start stamps [s]


def on_trig(a):
    for s in a.status:
        if s.message == "cycle_start":
            events.append(a.header.stamp.sec + 1e-9 * a.header.stamp.nanosec)


reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
node.create_subscription(DiagnosticArray, NS + "/wave_trigger", on_trig, reliable)
sp_pub = node.create_publisher(PoseStamped, NS + "/setpoint", reliable)
cset = node.create_client(SetParameters, NS + "/controller/set_parameters")
tset = node.create_client(SetParameters, NS + "/trajectory/set_parameters")
dump_srv = node.create_client(Trigger, NS + "/controller/recorder/dump")
for c in (cset, tset, dump_srv):
    if not c.wait_for_service(timeout_sec=10):
        fail("parameter services not available")


def value(v):
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)
    if isinstance(v, list) and v and isinstance(v[0], str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=v)
    if isinstance(v, list):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(v))


def call(client, pairs, must=True):
    req = SetParameters.Request(parameters=[Parameter(name=n, value=value(v)) for n, v in pairs])
    fut = client.call_async(req)
    wait_for(fut.done, 10, "parameter answer")
    res = fut.result().results
    for (n, _), r in zip(pairs, res):
        if must and not r.successful:
            fail(f"parameter {n} refused: {r.reason}")
    return res


def setpoint(x):
    m = PoseStamped()
    m.header.frame_id = "planar_3dof_home"
    m.pose.position.x = x
    m.pose.orientation.w = 1.0
    sp_pub.publish(m)


def dump(name):
    """Ask for a dump into DIR/name; return (comment, header, rows as floats)."""
    path = os.path.join(DIR, name)
    call(cset, [("recorder.dump_path", path)])
    wait_for(lambda: os.path.exists(path), 5, f"dump {path}")
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines[0].startswith("#"):
        fail(f"{name}: no comment line: {lines[0]!r}")
    rows = list(csv.reader(lines[1:]))
    return lines[0], rows[0], [[float(v) for v in r] for r in rows[1:]]


def trigger_time(comment):
    m = re.search(r"trigger \w+ at t = ([0-9.]+) s", comment)
    if not m:
        fail(f"no trigger time in {comment!r}")
    return float(m.group(1))


def check_grid(name, rows):
    dts = [b[0] - a[0] for a, b in zip(rows, rows[1:])]
    # Strictly increasing, no gap of 20 periods; a late tick is followed by a short one (the
    # loop keeps its schedule), so the rate itself is judged by the mean below.
    if not all(0 < d < 20 / RATE for d in dts):
        fail(f"{name}: sample spacing {min(dts):.6f}..{max(dts):.6f} s is not the servo period")
    mean = (rows[-1][0] - rows[0][0]) / (len(rows) - 1)
    # One sample per pose: the wall-clock loop's period, which a loaded machine stretches
    # (1.0 ms measured once while a build ran), never shortens.
    if not 0.95 < mean * RATE < 1.5:
        fail(f"{name}: mean spacing {mean*1e3:.4f} ms is not 1/{RATE} Hz (to -5 %/+50 %)")
    return mean


# Settle at home, then arm the step record.
setpoint(0.0)
spin(1.0)
N, PRE = 620, 124
# One parameter at a time is checked, in this order: the trigger's signal before the trigger.
call(cset, [("recorder.signals", SIGNALS), ("recorder.points", N), ("recorder.pre_trigger", PRE),
            ("recorder.trigger_signal", "setpoint_x"), ("recorder.trigger_level", 1e-6),
            ("recorder.trigger", "step"), ("recorder.enabled", True)])
spin(0.5)
setpoint(5e-6)
spin(1.0)                      # 620 samples take 0.5 s at 1.24 kHz
comment, head, rows = dump("step.csv")
want = ["time"] + [f"{'cmd' if s.startswith('ppca') else 'meas' if s.startswith(('pose', 'probe')) else 'aux'}:{s}"
                   f"[{'rad' if s.endswith('theta') else 'm'}]" for s in SIGNALS]
if head != want:
    fail(f"step.csv header {head} is not {want}")
if len(rows) != N:
    fail(f"step.csv: {len(rows)} rows, want {N}")
sx = [r[1] for r in rows]
if any(v != 0.0 for v in sx[:PRE]) or any(abs(v - 5e-6) > 1e-15 for v in sx[PRE:]):
    fail(f"step.csv: setpoint_x is not 0 for the {PRE} pre-trigger rows and 5 um after: "
         f"{sx[PRE-2:PRE+2]}")
t_trig = trigger_time(comment)
if abs(rows[PRE][0] - t_trig) > 1e-8:
    fail(f"step.csv: row {PRE} at {rows[PRE][0]:.9f} s, trigger at {t_trig:.9f} s")
mean = check_grid("step.csv", rows)
px = [r[1 + SIGNALS.index("pose_x")] for r in rows]
probe = [r[1 + SIGNALS.index("probe_1")] for r in rows]
print(f"step.csv: {len(rows)} rows, {PRE} before the trigger at {t_trig:.6f} s, mean spacing "
      f"{mean*1e6:.1f} us; pose_x {px[PRE-1]*1e6:.3f} -> {px[-1]*1e6:.3f} um; "
      f"probe_1 {probe[PRE-1]*1e6:.3f} -> {probe[-1]*1e6:.3f} um", flush=True)
if not 4e-6 < px[-1] < 6e-6:
    fail(f"step.csv: pose_x {px[-1]*1e6:.3f} um 0.4 s after a 5 um step")
if abs(probe[-1] - probe[PRE - 1]) < 1e-6:
    fail("step.csv: probe_1 did not move with a 5 um step")



def dump_call():
    fut = dump_srv.call_async(Trigger.Request())
    wait_for(fut.done, 10, "recorder/dump answer")
    return fut.result()


# The same record by the dump service (to the same path), then as a bag.
r = dump_call()
if not (r.success and f"{N} samples" in r.message):
    fail(f"recorder/dump: {r.success} {r.message!r}")
print("recorder/dump:", r.message, flush=True)
bag = os.path.join(DIR, "step_bag")
call(cset, [("recorder.dump_path", bag)])
wait_for(lambda: os.path.exists(os.path.join(bag, "metadata.yaml")), 5, f"bag {bag}")
spin(0.5)
with AnyReader([__import__("pathlib").Path(bag)]) as reader:
    got = {}
    for conn, _, raw in reader.messages():
        got.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
counts = {t: len(v) for t, v in got.items()}
print("step_bag (rosbags reader):", counts, flush=True)
for t in ("sensors", "actuator_command", "pose", "controller/recorder"):
    if counts.get(f"{NS}/{t}") != N:
        fail(f"step_bag: {NS}/{t} has {counts.get(NS + '/' + t)} messages, want {N}")
probe_bag = [m.value[0] for m in got[NS + "/sensors"]]
if max(abs(a - b) for a, b in zip(probe_bag, probe)) > 0.0:
    fail("step_bag: probe_1 differs from the CSV dump of the same record")
px_bag = [m.pose.position.x for m in got[NS + "/pose"]]
if max(abs(a - b) for a, b in zip(px_bag, px)) > 0.0:
    fail("step_bag: pose x differs from the CSV dump of the same record")
r = dump_call()
if r.success or "exists" not in r.message:
    fail(f"recorder/dump onto an existing bag was not refused by name: {r.message!r}")
print("recorder/dump refused:", r.message, flush=True)

# Wave trigger: the trajectory node's sine starts the record.
N2, PRE2, AMP, F = 620, 62, 2e-6, 2.0
call(cset, [("recorder.points", N2), ("recorder.pre_trigger", PRE2),
            ("recorder.trigger", "wave"), ("recorder.trigger_signal", "")])
call(tset, [("wave.segments", ["sine"]), ("wave.duration_s", [0.5]), ("wave.amplitude", [AMP]),
            ("wave.frequency_hz", [F]), ("wave.cycles", 1)])
spin(0.5)
call(tset, [("wave_enabled", True)])
wait_for(lambda: events, 5, "wave cycle_start event")
spin(1.0)
comment, head, rows = dump("wave.csv")
if len(rows) != N2:
    fail(f"wave.csv: {len(rows)} rows, want {N2}")
t_trig = trigger_time(comment)
lag = t_trig - events[0]
sx = [r[1] for r in rows]
# The sine of the set-points the controller took, against the event's clock. Judged by the
# median: on a wall clock a scheduling stall of the trajectory node holds a few set-points
# late (once 1.7 um off for ~70 ms on a loaded machine), which the largest deviation shows.
devs = sorted(abs(v - AMP * math.sin(2 * math.pi * F * (t - events[0])))
              for t, v in zip([r[0] for r in rows[PRE2 + 5:]], sx[PRE2 + 5:]))
dev, worst = devs[len(devs) // 2], devs[-1]
print(f"wave.csv: trigger {lag*1e3:.2f} ms after the cycle_start event's stamp; set-point x "
      f"before it {sx[0]*1e6:.3f} um; after it off the sine by {dev*1e9:.1f} nm (median), "
      f"{worst*1e9:.1f} nm at most", flush=True)
if not -1 / RATE < lag < 10 / RATE:
    fail(f"wave.csv: trigger {lag*1e3:.2f} ms from the wave start (want within 8 ms after)")
if any(abs(v - 5e-6) > 1e-15 for v in sx[:PRE2]):
    fail(f"wave.csv: pre-trigger set-points are not the old 5 um: {sx[:3]}")
if dev > 0.1 * AMP:
    fail(f"wave.csv: set-points after the trigger are off the sine by {dev*1e9:.1f} nm (median)")

# Threshold trigger: the fused pose x crossing 2.5 um upwards on a 0 -> 5 um step.
setpoint(0.0)
spin(1.0)
LEVEL = 2.5e-6
call(cset, [("recorder.points", N), ("recorder.pre_trigger", PRE),
            ("recorder.trigger_signal", "pose_x"), ("recorder.trigger_level", LEVEL),
            ("recorder.trigger_rising", True), ("recorder.trigger", "threshold")])
spin(0.5)
setpoint(5e-6)
spin(1.0)
comment, head, rows = dump("threshold.csv")
px = [r[1 + SIGNALS.index("pose_x")] for r in rows]
if len(rows) != N or not (px[PRE - 1] < LEVEL <= px[PRE]):
    fail(f"threshold.csv: {len(rows)} rows; pose_x around row {PRE}: "
         f"{[round(v * 1e6, 3) for v in px[PRE - 2:PRE + 2]]} um, level {LEVEL * 1e6} um")
if abs(rows[PRE][0] - trigger_time(comment)) > 1e-8:
    fail("threshold.csv: the trigger time is not row {PRE}'s")
print(f"threshold.csv: pose_x {px[PRE - 1] * 1e6:.3f} -> {px[PRE] * 1e6:.3f} um across row {PRE} "
      f"(level {LEVEL * 1e6} um, rising)", flush=True)

r = call(cset, [("recorder.signals", ["setpoint_x", "nonsense"])], must=False)[0]
if r.successful or "recorder.signals" not in r.reason:
    fail(f"a bad signal name was not refused by name: {r.reason!r}")
print("refused:", r.reason, flush=True)
print("peer: all checks passed")
