"""The hexapod controller's command clamp from a real ROS 2 peer (issue 16 part 1): set-points
are checked against the legs' strokes less `travel_margin_pa`, and the pose command — the
reference plus the integral of the model error — is clamped to the same usable strokes. A
set-point at the edge of the reachable set (FLEXSTAGE_REACH_EDGE_RAD: pitch = yaw = t with a
4 µm lift, the largest t the controller's own check accepts, computed by
nodes/tests/limits_peer_stages.rs) is accepted and its leg commands are clamped. Checked: a
set-point just past the edge is refused as `unreachable`; the move to the edge has its command
clamped (`command_clamped_periods` grows on /diagnostics and a WARN says when clamping starts);
the leg references on `actuator_command` never leave the stroke; and the stage ends in one of
the stated states: on target; held at the clamp within the saturation guard's
`saturation_error` of the target, still clamped, no trip (the integral holds while the command
is clamped, so the shortfall the clamp leaves stays); or, if that shortfall exceeds
`saturation_error` for `saturation_periods`, tripped home by the saturation guard.

Run by nodes/tests/limits_peer_stages.rs with the hexapod node set launched.
"""
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from flexstage_msgs.msg import ActuatorCommand
from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data

from limits_common import LimitsPeer, axes_pose, fmt, pose_axes

NS = "/hexapod_6dof"
AXES = ["x", "y", "z", "roll", "pitch", "yaw"]
LIFT = 4e-6
EDGE = float(os.environ["FLEXSTAGE_REACH_EDGE_RAD"])
# params/hexapod_6dof.yaml: the leg stroke 0 … 250 bar = 0 … 22.97 µm (docs/limits.md), the
# saturation guard's error bound.
STROKE = (0.0, 22.97e-6)
SATURATION_ERROR = [1e-6] * 3 + [10e-6] * 3
P = LimitsPeer(NS, "flexstage_limits_clamp_peer")
spin, check, refused = P.spin, P.check, P.refused
running, warns, refs, poses = [], [], [], []


def on_diag(a):
    for s in a.status:
        if s.name != NS + "/controller":
            continue
        kv = {k.key: k.value for k in s.values}
        if s.message == "running" and "command_clamped_periods" in kv:
            running.append((time.time(), int(kv["command_clamped_periods"])))
        elif "clamped to the legs' strokes" in s.message:
            warns.append((time.time(), s.message))


P.node.create_subscription(ActuatorCommand, NS + "/actuator_command", lambda m: refs.append((time.time(), list(m.setpoint))), 100)
P.node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), pose_axes(AXES, m.pose))), qos_profile_sensor_data)
P.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 1000)
P.follow()

deadline = time.time() + 30
while not (running and poses) and time.time() < deadline:
    spin(0.1)
if not running or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no running status or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
P.t0 = t_start = time.time()


def sp(t):
    return [0.0, 0.0, LIFT, 0.0, t, t]


# Home first (the stage starts there, or re-arms from a start-up trip), settled.
t_home = P.move_and_wait(axes_pose(AXES, [0.0] * 6), dict(zip(AXES, [0.0] * 6)), 10.0)
check(t_home is not None, f"home: on target after {t_home if t_home is None else round(t_home, 2)} s")
# The set-point passes through a quaternion: its angles come back to ~1 nrad, so the case
# keeps 0.1 µrad from the edge on either side.
n0 = refused("unreachable")
P.sp_pub.publish(axes_pose(AXES, sp(EDGE + 1e-7)))
spin(0.5)
check(refused("unreachable") == n0 + 1, f"pitch = yaw = {(EDGE + 1e-7) * 1e6:.3f} µrad (0.1 µrad past the edge): refused as unreachable ({refused('unreachable') - n0})")
spin(0.6)
c0 = running[-1][1]
t0 = time.time()
target = sp(EDGE - 1e-7)
t_on = P.move_and_wait(axes_pose(AXES, target), dict(zip(AXES, target)), 8.0)
spin(0.6)
c1 = running[-1][1]
check(refused("unreachable") == n0 + 1, f"0.1 µrad inside the edge {fmt(target)}: accepted")
check(c1 > c0, f"move to the edge: command_clamped_periods {c0} -> {c1}")
w = [m for t, m in warns if t >= t0]
check(bool(w), f"WARN on /diagnostics when clamping starts: {w[0][:150] if w else None}")
legs = [x for t, v in refs if t >= t_start for x in v]
check(legs and STROKE[0] <= min(legs) and max(legs) <= STROKE[1], f"leg references {min(legs):.4e} … {max(legs):.4e} m inside the stroke {STROKE} ({len(legs)} values)")
now = [v for t, v in poses if t >= time.time() - 0.3]
err = [max(abs(v[i] - target[i]) for v in now) for i in range(6)] if now else None
trips = [m for t, m in P.trips if t >= t0]
if t_on is not None:
    print(f"figure: on target after {t_on:.2f} s", flush=True)
elif trips:
    # The shortfall the clamp left grew past saturation_error for saturation_periods: the
    # saturation guard's trip to home, with its reason.
    check("saturated" in trips[0], f"not on target within 8 s: tripped by the saturation guard ({trips[0][:160]})")
else:
    # Held at the clamp: the shortfall it leaves is inside the saturation guard's bound, so
    # the stage holds there, reported as clamped, and is not tripped.
    check(err is not None and all(e <= b for e, b in zip(err, SATURATION_ERROR)),
          f"not on target within 8 s: held at the clamp, error {fmt(err) if err else None} within saturation_error {fmt(SATURATION_ERROR)}, no trip")
    spin(1.0)
    check(running[-1][1] > c1, f"still held at the clamp: command_clamped_periods {c1} -> {running[-1][1]}")
print(f"figure: clamped periods during the move {c1 - c0}; trips {trips[:1]}", flush=True)
P.finish()
