"""The hexapod controller's command clamp from a real ROS 2 peer (issue 16 part 1): set-points
are checked against the legs' strokes less `travel_margin_pa`, but the pose command is the
reference plus the integral, which winds up while the leg loops lag a move. A move from home to
a set-point at the edge of the reachable set (found from outside by bisection on the
controller's `unreachable` refusals) so has its command clamped: `command_clamped_periods` on
/diagnostics grows, a WARN says when clamping starts, the leg references on `actuator_command`
stay inside the stroke, and the stage still settles on the target.

Run by nodes/tests/limits_peer_stages.rs with the hexapod node set launched.
"""
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from flexstage_msgs.msg import ActuatorCommand

from limits_common import LimitsPeer, axes_pose, fmt

NS = "/hexapod_6dof"
AXES = ["x", "y", "z", "roll", "pitch", "yaw"]
# Pitch and yaw at 44 µrad load leg 3 (docs/limits.md: at 50 µrad it needs 21.97 µm of the usable
# 20.77 µm); the lift z then finds the edge between −4 and +4 µm (inside the box less margin).
TILT = 44e-6
STROKE = (0.0, 22.97e-6)
P = LimitsPeer(NS, "flexstage_limits_clamp_peer")
spin, check, refused = P.spin, P.check, P.refused
running, warns, commands = [], [], []


def on_diag(a):
    for s in a.status:
        if s.name != NS + "/controller":
            continue
        kv = {k.key: k.value for k in s.values}
        if s.message == "running" and "command_clamped_periods" in kv:
            running.append((time.time(), int(kv["command_clamped_periods"])))
        elif "clamped to the legs' strokes" in s.message:
            warns.append((time.time(), s.message))


P.node.create_subscription(ActuatorCommand, NS + "/actuator_command", lambda m: commands.append((time.time(), list(m.value))), 100)
P.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 1000)
P.follow()

deadline = time.time() + 30
while not running and time.time() < deadline:
    spin(0.1)
if not running or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no running status or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
P.t0 = t_start = time.time()


def sp(z):
    return [0.0, 0.0, z, 0.0, TILT, TILT]


def accepted(z):
    """Whether the controller takes the set-point at lift `z` (no new `unreachable` refusal)."""
    n0 = refused("unreachable")
    P.sp_pub.publish(axes_pose(AXES, sp(z)))
    spin(0.25)
    return refused("unreachable") == n0


lo, hi = -4e-6, 4e-6
check(accepted(lo) and not accepted(hi), f"edge bracketed: z {lo:g} taken, {hi:g} refused as unreachable")
while hi - lo > 2e-9:
    mid = 0.5 * (lo + hi)
    if accepted(mid):
        lo = mid
    else:
        hi = mid
print(f"figure: edge of reach at z = {lo * 1e6:.4f} µm (pitch = yaw = {TILT * 1e6:g} µrad)", flush=True)

# Back home, settled, then the move to the edge.
t_home = P.move_and_wait(axes_pose(AXES, [0.0] * 6), dict(zip(AXES, [0.0] * 6)), 10.0)
check(t_home is not None, f"home: on target after {t_home if t_home is None else round(t_home, 2)} s")
spin(0.6)
c0 = running[-1][1]
t0 = time.time()
target = sp(lo)
t_on = P.move_and_wait(axes_pose(AXES, target), dict(zip(AXES, target)), 10.0)
spin(0.6)
c1 = running[-1][1]
check(c1 > c0, f"move to the edge {fmt(target)}: command_clamped_periods {c0} -> {c1}")
w = [m for t, m in warns if t >= t0]
check(bool(w), f"WARN on /diagnostics when clamping starts: {w[0][:120] if w else None}")
check(t_on is not None, f"and still on target after {t_on if t_on is None else round(t_on, 2)} s")
legs = [x for t, v in commands if t >= t_start for x in v]
check(legs and STROKE[0] <= min(legs) and max(legs) <= STROKE[1], f"leg references {min(legs):.4e} … {max(legs):.4e} m inside the stroke {STROKE} ({len(legs)} values)")
P.finish()
