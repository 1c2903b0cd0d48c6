"""A plant fault the controller's loop model does not cover, from a real ROS 2 peer (issue 16
part 1: "a divergence guard that trips to the safe state"): stage_sim runs with one actuator
miswired (its leads swapped, `apa_wiring`, set by nodes/tests/limits_peer_stages.rs), so the
loop, stable on the model, diverges (the hexapod: one valve coil swapped, `valve_wiring`).
Checked: the guard trips (an ERROR on /diagnostics) within the documented periods of the
tracking error leaving its bound; the controller then sends the safe state's command (zero:
rest, home); the actuator commands stay inside their range; a new accepted set-point re-arms
the guard, which trips again since the fault is still there.

FLEXSTAGE_STAGE names the stage. Every failed check is recorded; exit non-zero at the end.
"""
import math
import os
import sys
import time

from rclpy.qos import qos_profile_sensor_data
from diagnostic_msgs.msg import DiagnosticArray
from flexstage_msgs.msg import ActuatorCommand, TaskCommand
from geometry_msgs.msg import PoseStamped

from limits_common import LimitsPeer, axes_pose, fmt, pose_axes

# Per stage: axes, the box (docs/limits.md), the guard's divergence_error and periods and the
# control period (params file), the set-points, the range of the actuator commands
# (`actuator_command`: the APAs' −20 … 150 V; the legs' stroke 0 … 250 bar = 0 … 22.97 µm),
# the largest pose from the safe state's once the trip settled (None: not expected back).
STAGES = {
    "tripod_3axis": dict(
        axes=["z", "theta_x", "theta_y"], box=[80e-6, 1e-3, 1e-3],
        error=[20e-6, 0.3e-3, 0.3e-3], periods=100, dt=1e-3,
        moves=[[20e-6, 0.0, 0.0], [10e-6, 50e-6, 0.0]],
        command=(-20.0, 150.0), rest_within=[2e-6, 50e-6, 50e-6],
    ),
    # A swapped valve coil makes that leg's own loop (in hydraulic_valve_driver) run away to
    # the end of its pressure range: the controller's home command cannot bring it back, so
    # only the trip, the home command and the re-arm are checked, not the pose at home.
    "hexapod_6dof": dict(
        axes=["x", "y", "z", "roll", "pitch", "yaw"], box=[5e-6] * 3 + [5e-5] * 3,
        error=[5e-6] * 3 + [5e-5] * 3, periods=200, dt=1e-3,
        moves=[[1e-6, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1e-6, 0.0, 0.0, 0.0, 0.0]],
        command=(0.0, 22.97e-6), rest_within=None,
    ),
}
STAGE = os.environ["FLEXSTAGE_STAGE"]
C = STAGES[STAGE]
NS = "/" + STAGE
AXES = C["axes"]
P = LimitsPeer(NS, "flexstage_limits_diverge_peer")
spin, check = P.spin, P.check
poses, commands, task, diag = [], [], [], []


def on_diag(a):
    for s in a.status:
        if s.name == NS + "/controller" and ("tripped" in s.message or "re-armed" in s.message):
            diag.append((time.time(), s.level, s.message))


P.node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), pose_axes(AXES, m.pose))), qos_profile_sensor_data)
P.node.create_subscription(TaskCommand, NS + "/task_command", lambda m: task.append((time.time(), list(m.value))), 100)
P.node.create_subscription(ActuatorCommand, NS + "/actuator_command", lambda m: commands.append((time.time(), list(m.value))), 100)
P.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 1000)
P.follow()

deadline = time.time() + 30
while not poses and time.time() < deadline:
    spin(0.1)
if not poses or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no pose or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
spin(2.0)
P.t0 = t_start = time.time()


def trip_after(t0, timeout):
    """The first trip (ERROR) after `t0`, waiting up to `timeout` s: (time, message) or None."""
    end = t0 + timeout
    while time.time() < end:
        spin(0.01)
        hit = [(t, m) for t, lvl, m in diag if t >= t0 and lvl == 2]
        if hit:
            return hit[0]
    return None


def first_over(t0, t1):
    """When the tracking error first left its bound after `t0` (pose against the target)."""
    for t, v in poses:
        if t0 <= t <= t1 and any(not abs(x - r) <= e for x, r, e in zip(v, target, C["error"])):
            return t
    return None


bound = C["periods"] * C["dt"]
for i, target in enumerate(C["moves"]):
    t0 = time.time()
    P.sp_pub.publish(axes_pose(AXES, target))
    trip = trip_after(t0, 5.0)
    rearmed = [m for t, lvl, m in diag if t >= t0 and "re-armed" in m]
    check(i == 0 or bool(rearmed), f"set-point {fmt(target)}: guard re-armed ({rearmed[:1]})")
    check(trip is not None, f"set-point {fmt(target)}: guard tripped {None if trip is None else round(trip[0] - t0, 3)} s after it ({trip[1][:150] if trip else diag[-3:]})")
    if trip is None:
        continue
    t_over = first_over(t0, trip[0])
    late = None if t_over is None else trip[0] - t_over
    # The pose the peer sees and the ERROR it receives both pass DDS: 50 ms of slack.
    check(late is not None and late <= bound + 0.05,
          f"tripped {late if late is None else round(late, 3)} s after the tracking error first left {fmt(C['error'])} (guard: {C['periods']} periods = {bound} s, 0.05 s slack)")
    sel = [v for t, v in poses if t0 <= t <= trip[0] + 0.05]
    worst = max((abs(x) / b for v in sel for x, b in zip(v, C["box"])), default=float("nan"))
    print(f"figure: worst |axis|/box up to the trip {worst:.3f} over {len(sel)} poses", flush=True)
    spin(1.5)
    last = [v for t, v in task if t >= time.time() - 0.3]
    check(last and all(x == 0.0 for v in last for x in v),
          f"safe state: the last {len(last)} task commands all zero (home / rest) ({last[-1] if last else None})")
    now = [v for t, v in poses if t >= time.time() - 0.2]
    if C["rest_within"]:
        check(now and all(abs(x) <= w for v in now for x, w in zip(v, C["rest_within"])),
              f"safe state: pose {fmt(now[-1]) if now else None} within {fmt(C['rest_within'])} of it")
    else:
        print(f"figure: pose after the trip {fmt(now[-1]) if now else None}", flush=True)

lo, hi = C["command"]
outs = [x for t, v in commands if t >= t_start for x in v]
check(outs and lo <= min(outs) and max(outs) <= hi, f"actuator commands {min(outs, default=math.nan):.4g} … {max(outs, default=math.nan):.4g} (range {lo:g} … {hi:g}, {len(outs)} values)")
P.finish()
