"""The planar controller's servo filters from a real ROS 2 peer (issue 17 part 1).

Run by nodes/tests/servo_peer.rs with the planar node set and the trajectory node launched.
The trajectory node plays a sine of FLEXSTAGE_SINE_HZ on x; the pose's amplitude at that
frequency is fitted (least squares on sin, cos, offset and drift, over whole periods, by the
pose stamps) before, during and after a notch at the same frequency set live. The ratio must
match the loop model's FLEXSTAGE_NOTCH_PREDICTED, the switch must not kick the stage, and a
notch above 0.45 x the servo rate must be refused naming the field.
"""
import math
import os
import time

import numpy as np
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy

from peer_common import fail, node, spin, wait_for

NS = "/planar_3dof"
F = float(os.environ["FLEXSTAGE_SINE_HZ"])
PREDICTED = float(os.environ["FLEXSTAGE_NOTCH_PREDICTED"])
REJECTION, WIDTH = (float(v) for v in os.environ["FLEXSTAGE_NOTCH"].split(","))
AMP = 2e-6            # injected sine amplitude [m]
WINDOW = 12 / F       # fit window: twelve periods [s]
poses = []            # (stamp [s], x [m])


def on_pose(m):
    poses.append((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, m.pose.position.x))


# Kept by stamp with a deep queue; a spinning Python peer takes roughly half of the 1.24 kHz
# poses, which is plenty for a least-squares fit at 5 Hz.
node.create_subscription(PoseStamped, NS + "/pose", on_pose,
                         QoSProfile(depth=5000, reliability=ReliabilityPolicy.BEST_EFFORT))
cset = node.create_client(SetParameters, NS + "/controller/set_parameters")
tset = node.create_client(SetParameters, NS + "/trajectory/set_parameters")
for c in (cset, tset):
    if not c.wait_for_service(timeout_sec=10):
        fail("parameter services not available")


def call(client, names_values):
    ps = []
    for name, v in names_values:
        if isinstance(v, bool):
            pv = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
        elif isinstance(v, str):
            pv = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)
        elif isinstance(v, list):
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)
        else:
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(v))
        ps.append(Parameter(name=name, value=pv))
    fut = client.call_async(SetParameters.Request(parameters=ps))
    wait_for(fut.done, 10, "parameter answer")
    return fut.result().results


def amplitude(t0, t1):
    """Amplitude [m] at F of the pose x between stamps t0 and t1."""
    wait_for(lambda: poses[-1][0] >= t1, 5, f"pose stamped after {t1:.2f} s")
    sel = [(t, x) for t, x in poses if t0 <= t < t1]
    if len(sel) < 0.2 * 1240 * (t1 - t0):
        fail(f"only {len(sel)} poses in [{t0:.2f}, {t1:.2f}] s")
    t = np.array([s[0] for s in sel]) - t0
    x = np.array([s[1] for s in sel])
    w = 2 * math.pi * F
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), t])
    c, *_ = np.linalg.lstsq(a, x, rcond=None)
    return math.hypot(c[0], c[1])


def stamp_now():
    """Now on the pose stamps' clock (wall-clock ROS time: the nodes run without sim time);
    not the last pose's stamp, which lags by the peer's receive backlog."""
    wait_for(lambda: poses, 5, "pose")
    return time.time()


for r in call(tset, [("program.kind", "sine"), ("program.amplitude", AMP),
                     ("program.frequency_hz", F), ("program.periods", 30 * F),
                     ("program.approach_s", 0.1), ("program.dwell_s", 0.0)]):
    if not r.successful:
        fail(f"trajectory parameter refused: {r.reason}")
call(tset, [("enabled", True)])
spin(1.0)
t = stamp_now()
spin(WINDOW + 0.1)
a0 = amplitude(t, t + WINDOW)

r = call(cset, [("servo.notch1.frequency_hz", [F]), ("servo.notch1.rejection", [REJECTION]),
                ("servo.notch1.width_hz", [WIDTH])])[0]
if not r.successful:
    fail(f"notch at {F} Hz refused: {r.reason}")
t_on = stamp_now()
spin(1.0 + WINDOW + 0.1)     # the loop with the notch settles in ~0.15 s (loop model)
a1 = amplitude(t_on + 1.0, t_on + 1.0 + WINDOW)
# No bump: across the switch, |x| stays within 1.25 x the sine's amplitude.
near = [x for s, x in poses if t_on - 0.2 <= s < t_on + 1.0]
excursion = max(abs(x) for x in near)

r = call(cset, [("servo.notch1.frequency_hz", [0.0])])[0]
if not r.successful:
    fail(f"notch off refused: {r.reason}")
t_off = stamp_now()
spin(1.0 + WINDOW + 0.1)
a2 = amplitude(t_off + 1.0, t_off + 1.0 + WINDOW)

ratio = a1 / a0
print(f"{F} Hz pose amplitude: without notch {a0*1e6:.3f} um, with notch {a1*1e6:.3f} um, "
      f"off again {a2*1e6:.3f} um; ratio {ratio:.3f} (loop model {PREDICTED:.3f}); "
      f"largest |x| across the switch {excursion*1e6:.3f} um", flush=True)
if not 0.7 * AMP < a0 < 1.5 * AMP:
    fail(f"the {F} Hz sine of {AMP*1e6} um is not tracked: {a0*1e6:.3f} um")
if not abs(ratio - PREDICTED) < 0.2 * PREDICTED:
    fail(f"notch ratio {ratio:.3f} is not the loop model's {PREDICTED:.3f} +- 20 %")
if not abs(a2 - a0) < 0.1 * a0:
    fail(f"notch off: amplitude {a2*1e6:.3f} um is not back to {a0*1e6:.3f} um")
if excursion > 1.25 * a0:
    fail(f"bump: |x| reached {excursion*1e6:.3f} um across the switch (sine {a0*1e6:.3f} um)")

r = call(cset, [("servo.notch1.frequency_hz", [600.0])])[0]
if r.successful or "notch1.frequency_hz" not in r.reason:
    fail(f"a 600 Hz notch on the 1240 Hz loop was not refused by name: {r.reason!r}")
print("refused:", r.reason, flush=True)
call(tset, [("enabled", False)])
print("peer: all checks passed")
