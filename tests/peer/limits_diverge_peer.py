"""A plant fault the controller's loop model does not cover, from a real ROS 2 peer (issue 16
part 1: "a divergence guard that trips to the safe state"): stage_sim runs with one actuator
miswired (the tripod: an APA's leads swapped, `apa_wiring`; the hexapod: a valve coil's,
`valve_wiring`; set by nodes/tests/limits_peer_stages.rs). The clamp downstream then holds the
tracking error inside `divergence_error`; the saturation guard (following error while the
command is clamped) trips. Checked: the guard trips (an ERROR on /diagnostics) within its
documented periods of the clamp; the controller then sends the safe state's command (zero:
rest, home); the actuator outputs stay inside their ranges throughout; a new accepted set-point
re-arms the guard, which trips again while the fault is there; with the fault removed live
(stage_sim's wiring parameter, the only one it takes live) the next set-point re-arms and is
reached on target.

FLEXSTAGE_STAGE names the stage. Every failed check is recorded; exit non-zero at the end.
"""
import math
import os
import sys
import time

from rclpy.qos import qos_profile_sensor_data
from diagnostic_msgs.msg import DiagnosticArray
from flexstage_msgs.msg import ActuatorCommand, ActuatorState, TaskCommand
from geometry_msgs.msg import PoseStamped

from limits_common import LimitsPeer, axes_pose, fmt, level, pose_axes

# Per stage (values of params/<stage>.yaml and docs/limits.md): axes; the fault parameter and
# its healthy value; the guards' periods and the control period; the set-points (two with the
# fault, one after it is removed); the ranges of what reaches the actuators — the APAs'
# applied voltage (−20 … 150 V, `actuator_state.output`), the legs' references (the stroke
# 0 … 22.97 µm, `actuator_command`) and pressure demands (0 … 250 bar, `actuator_state.drive`);
# how far from the safe state's pose the stage must come back to once tripped (None: not
# expected while the fault is there) and the timeout of the last move.
STAGES = {
    # APA c's leads swapped: the loop pushes it to 150 V, which lowers that corner.
    "tripod_3axis": dict(
        axes=["z", "theta_x", "theta_y"], fault=("apa_wiring", [1.0, 1.0, -1.0], [1.0, 1.0, 1.0]),
        divergence_periods=100, saturation_periods=200, dt=1e-3,
        moves=[[20e-6, 0.0, 0.0], [10e-6, 50e-6, 0.0]], after=[15e-6, 0.0, 0.0],
        applied=(-20.0, 150.0), references=None, demand=None,
        rest_within=[5e-6, 50e-6, 50e-6], timeout=3.0,
    ),
    # Leg 1's valve coil swapped: its own LVDT loop in hydraulic_valve_driver runs away to the
    # end of the pressure range, so the home command cannot bring the platform home.
    "hexapod_6dof": dict(
        axes=["x", "y", "z", "roll", "pitch", "yaw"],
        fault=("valve_wiring", [-1.0] + [1.0] * 5, [1.0] * 6),
        divergence_periods=200, saturation_periods=1000, dt=1e-3,
        moves=[[1e-6, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1e-6, 0.0, 0.0, 0.0, 0.0]],
        after=[-1e-6, 1e-6, 1e-6, 0.0, 5e-6, 0.0],
        applied=None, references=(0.0, 22.97e-6), demand=(0.0, 250e5),
        rest_within=None, timeout=10.0,
    ),
}
STAGE = os.environ["FLEXSTAGE_STAGE"]
C = STAGES[STAGE]
NS = "/" + STAGE
AXES = C["axes"]
P = LimitsPeer(NS, "flexstage_limits_diverge_peer")
spin, check = P.spin, P.check
poses, task, refs, states, diag = [], [], [], [], []
CLAMPED = ActuatorState.CLAMPED


def on_diag(a):
    for s in a.status:
        if s.name == NS + "/controller" and ("tripped" in s.message or "re-armed" in s.message):
            diag.append((time.time(), level(s), s.message))


def on_state(m):
    st = [x[0] if isinstance(x, (bytes, bytearray)) else int(x) for x in m.status]
    states.append((time.time(), list(m.output), list(m.drive), any(x == CLAMPED for x in st)))


P.node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), pose_axes(AXES, m.pose))), qos_profile_sensor_data)
P.node.create_subscription(TaskCommand, NS + "/task_command", lambda m: task.append((time.time(), list(m.value))), 100)
P.node.create_subscription(ActuatorCommand, NS + "/actuator_command", lambda m: refs.append((time.time(), list(m.setpoint))), 100)
P.node.create_subscription(ActuatorState, NS + "/actuator_state", on_state, qos_profile_sensor_data)
P.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 1000)
P.follow()

deadline = time.time() + 30
while not (poses and states) and time.time() < deadline:
    spin(0.1)
if not poses or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no pose or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
spin(2.0)
P.t0 = t_start = time.time()
name, faulty, healthy = C["fault"]
early = [m for t, lvl, m in diag if lvl == 2]
print(f"figure: {name} = {faulty}; trips before the first set-point: {len(early)} {early[:1]}", flush=True)


def trip_after(t0, timeout):
    """The first trip (ERROR) after `t0`, waiting up to `timeout` s: (time, message) or None."""
    end = t0 + timeout
    while time.time() < end:
        spin(0.01)
        hit = [(t, m) for t, lvl, m in diag if t >= t0 and lvl == 2]
        if hit:
            return hit[0]
    return None


def clamp_span_start(t_trip):
    """When the actuators' clamp that ended in the trip at `t_trip` began, as the peer saw
    `actuator_state` (the start of the last unbroken run of clamped states before the trip)."""
    clamped = [t for t, _, _, c in states if c and t <= t_trip]
    if not clamped:
        return None
    start = clamped[-1]
    for t, _, _, c in reversed([s for s in states if s[0] <= clamped[-1]]):
        if not c:
            break
        start = t
    return start


def tripped_in_time(target, trip, t0):
    """The trip's reason and its time against the documented periods of its guard."""
    t, why = trip
    if "saturated" in why:
        # The set-point re-armed the guard and restarted its count, so a clamp that lasted
        # through the trip and the re-arm counts from the set-point.
        periods, began = C["saturation_periods"], clamp_span_start(t)
        since = None if began is None else max(began, t0)
        what = "the clamp began (actuator_state) or the set-point re-armed the guard"
    else:
        periods, since = C["divergence_periods"], t0
        what = "the set-point"
    bound = periods * C["dt"]
    late = None if since is None else t - since
    # The state the peer sees and the ERROR it receives both pass DDS, and the guard counts
    # the controller's periods, which stretch when a loaded 2-core machine makes the 1 kHz
    # loop overrun (1000 periods took 1.21 s at a load average of 11): a quarter of the bound
    # and 0.15 s of slack.
    slack = 0.25 * bound + 0.15
    check(late is not None and late <= bound + slack,
          f"set-point {fmt(target)}: tripped {late if late is None else round(late, 3)} s after {what} (guard: {periods} periods = {bound:g} s, {slack:.2f} s slack): {why[:170]}")


for i, target in enumerate(C["moves"]):
    t0 = time.time()
    P.sp_pub.publish(axes_pose(AXES, target))
    trip = trip_after(t0, 5.0)
    rearmed = [m for t, lvl, m in diag if t >= t0 and "re-armed" in m]
    check(i == 0 or bool(rearmed), f"set-point {fmt(target)}: guard re-armed ({rearmed[:1]})")
    check(trip is not None, f"set-point {fmt(target)}: guard tripped {None if trip is None else round(trip[0] - t0, 3)} s after it ({trip[1][:100] if trip else diag[-3:]})")
    if trip is None:
        continue
    tripped_in_time(target, trip, t0)
    spin(1.5)
    last = [v for t, v in task if t >= time.time() - 0.3]
    check(last and all(x == 0.0 for v in last for x in v),
          f"safe state: the last {len(last)} task commands all zero (rest / home) ({fmt(last[-1]) if last else None})")
    now = [v for t, v in poses if t >= time.time() - 0.2]
    if C["rest_within"]:
        check(now and all(abs(x) <= w for v in now for x, w in zip(v, C["rest_within"])),
              f"safe state: pose {fmt(now[-1]) if now else None} within {fmt(C['rest_within'])} of it")
    else:
        print(f"figure: pose after the trip {fmt(now[-1]) if now else None}", flush=True)

# Another stage_sim parameter live is refused (the plant is built from it at start).
r = P.set_param("real_time_factor", 2.0, node="stage_sim")
check(r is not None and not r.successful and name in r.reason, f"stage_sim real_time_factor live: refused ({r.reason[:120] if r else None})")
# The fault removed live; the safe state's command brings the stage back, then a set-point
# re-arms and is reached.
r = P.set_param(name, healthy, node="stage_sim")
check(r is not None and r.successful, f"stage_sim {name} = {healthy} live: accepted ({r.reason if r else None})")
spin(3.0)
t_fixed = time.time()
t_on = P.move_and_wait(axes_pose(AXES, C["after"]), dict(zip(AXES, C["after"])), C["timeout"])
rearmed = [m for t, lvl, m in diag if t >= t_fixed and "re-armed" in m]
check(bool(rearmed), f"fault removed: set-point {fmt(C['after'])} re-armed the guard")
check(t_on is not None, f"fault removed: on target after {t_on if t_on is None else round(t_on, 3)} s")
again = [m for t, lvl, m in diag if t >= t_fixed and lvl == 2]
check(not again, f"no trip after the fault was removed ({again[:1]})")


def span(rows):
    vals = [x for v in rows for x in v]
    return (min(vals, default=math.nan), max(vals, default=math.nan), len(vals))


sel = [s for s in states if s[0] >= t_start]
for key, idx, unit in [("applied", 1, "V"), ("demand", 2, "Pa")]:
    if C[key]:
        lo, hi = C[key]
        a, b, n = span([s[idx] for s in sel])
        check(n > 0 and lo <= a and b <= hi, f"actuator_state {key} {a:.4g} … {b:.4g} {unit} (range {lo:g} … {hi:g}, {n} values)")
a, b, n = span([v for t, v in refs if t >= t_start])
if C["references"]:
    lo, hi = C["references"]
    check(n > 0 and lo <= a and b <= hi, f"actuator_command leg references {a:.4e} … {b:.4e} m (stroke {lo:g} … {hi:g}, {n} values)")
else:
    print(f"figure: actuator_command demands {a:.4g} … {b:.4g} (the driver clamps them; {n} values)", flush=True)
P.finish()
