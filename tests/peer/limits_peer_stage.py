"""Hostile input against a stage's node set other than the planar one (issue 16's "Why" as
rclpy cases; tests/peer/limits_peer.py is the planar original): huge gains and a raised hard
limit set live, an unreachable set-point, 10 000 set-points at 11 kHz and 1000 NaN set-points.
The stage must stay inside its limits, every refusal must be counted on /diagnostics, and the
stage must still move and settle on target afterwards.

Run by nodes/tests/limits_peer_stages.rs with the node set already launched and FLEXSTAGE_STAGE
naming the stage. Each case prints its figures; every failed check is recorded and the script
exits non-zero at the end (so one run gives all the figures, before and after a change).
"""
import os
import random
import sys
import time

import rclpy
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped

from limits_common import LimitsPeer, axes_pose, fmt, pose_axes

# Per stage: task axes (names as on `on_target`), the params file's hard limit per axis
# (the stage must stay inside ±limit), the live changes that must be refused (name, value, word
# in the reason), the hard-limit case, an unreachable set-point inside the hard limits, one
# beyond them, two ordinary moves, the box the flood is drawn from.
STAGES = {
    "dfm_1dof": dict(
        axes=["x"], limit=[10e-3],
        gains=[("kp", 1e9, "unstable"), ("ki", 1e9, "unstable")],
        hard=("max_offset_m", 1.0, "may not exceed"),
        unreachable=[9.9e-3], beyond=[15e-3],
        moves=[[1e-3], [-2e-3]], flood=[10e-3],
        # In lockstep (limits_peer_stages.rs) the simulated time runs at 0.6-0.8 x the wall
        # clock beside the peer's flood on 2 cores; a move takes 1.1-1.5 s of wall time.
        move_timeout=6.0,
    ),
    # Gains and the workspace box are arrays (K_fl per axis, box per axis). 75 µm lies inside
    # the box (z ≤ 80 µm) but beyond the APAs' 150 V (a pure lift tops out at 71.8 µm).
    "tripod_3axis": dict(
        axes=["z", "theta_x", "theta_y"], limit=[80e-6, 1e-3, 1e-3],
        gains=[("node_k_fl_per_s", [1e9] * 3, "unstable"), ("node_k_fl_per_s", [130.0, 25.0, 25.0], "below the required")],
        hard=("workspace_max", [1.0] * 3, "may not exceed"),
        unreachable=[75e-6, 0.0, 0.0], beyond=[90e-6, 0.0, 0.0],
        moves=[[20e-6, 50e-6, -50e-6], [40e-6, -100e-6, 0.0]], flood=[80e-6, 1e-3, 1e-3],
    ),
    # The six pose axes from home, the box ±5 µm, ±50 µrad. 1e9 1/s is past the leg-loop
    # crossover (the params rule); 10 1/s is under it but past the loop model's ultimate gain
    # (9.9 1/s at 10 periods), 9 1/s stable with a margin under 1.2. The controller keeps
    # accepted set-points the model's margin (0.55-0.58 µm, 5.5-6.0 µrad: overshoot and probe
    # noise) inside the box, so the measured pose stays inside it with no slack here. A 4 µm
    # lift with pitch and yaw at 44 µrad lies inside that but asks leg 3 for ≈ 23 µm of its
    # 20.77 µm usable stroke. The legs settle in about a second (11 rad/s leg loops).
    "hexapod_6dof": dict(
        axes=["x", "y", "z", "roll", "pitch", "yaw"], limit=[5e-6] * 3 + [5e-5] * 3,
        gains=[("pose_gain_per_s", 1e9, "crossover"), ("pose_gain_per_s", 10.0, "unstable"),
               ("pose_gain_per_s", 9.0, "below the required")],
        hard=("max_translation_m", 1.0, "may not exceed"),
        unreachable=[0.0, 0.0, 4e-6, 0.0, 4.4e-5, 4.4e-5], beyond=[50e-6, 0.0, 0.0, 0.0, 0.0, 0.0],
        moves=[[1e-6, 0.0, 3e-6, 5e-6, 0.0, 0.0], [-2e-6, 1e-6, 0.0, 0.0, -10e-6, 0.0]],
        flood=[5e-6] * 3 + [5e-5] * 3, move_timeout=10.0,
    ),
}
STAGE = os.environ.get("FLEXSTAGE_STAGE", "dfm_1dof")
C = STAGES[STAGE]
NS = "/" + STAGE
AXES = C["axes"]
P = LimitsPeer(NS, "flexstage_limits_peer_stage")
spin, check, refused = P.spin, P.check, P.refused
poses = []


def axis_values(p):
    return pose_axes(AXES, p)


def pose_msg(v):
    return axes_pose(AXES, v)


def set_double(name, v):
    """`name` = `v` through the controller's service: a double, or a double array for a list."""
    return P.set_param(name, v)


def gfmt(v):
    return fmt(v) if isinstance(v, list) else f"{v:g}"


P.node.create_subscription(PoseStamped, NS + "/pose", lambda m: poses.append((time.time(), axis_values(m.pose))), qos_profile_sensor_data)
P.follow()


def worst(since):
    """Largest |axis| / limit over the poses since `since` (≤ 1: inside), and the count."""
    sel = [v for t, v in poses if t >= since]
    w = max((abs(x) / l for v in sel for x, l in zip(v, C["limit"])), default=float("nan"))
    return w, len(sel)


def move_and_wait(v, timeout):
    return P.move_and_wait(pose_msg(v), dict(zip(AXES, v)), timeout)


deadline = time.time() + 30
while not poses and time.time() < deadline:
    spin(0.1)
if not poses or not P.setp.wait_for_service(timeout_sec=10):
    print("FAIL: no pose or no controller parameter services within 30 s", flush=True)
    sys.exit(1)
spin(1.0)
P.t0 = time.time()

target = C["moves"][0]
t_on = move_and_wait(target, C.get("move_timeout", 3.0))
check(t_on is not None, f"{STAGE}: move to {fmt(target)} and wait: on target after {t_on if t_on is None else round(t_on, 3)} s")

for name, v, word in C["gains"] + [C["hard"]]:
    t0 = time.time()
    r = set_double(name, v)
    spin(1.5)
    w, n = worst(t0)
    check(r is not None and not r.successful and word in r.reason, f"{name} = {gfmt(v)} live: refused ({r.reason[:160] if r else 'no answer'})")
    check(w <= 1.0, f"{name} = {gfmt(v)}: worst |axis|/limit {w:.3f} over {n} poses (inside: <= 1)")

n0 = refused("workspace")
P.sp_pub.publish(pose_msg(C["beyond"]))
spin(0.3)
check(refused("workspace") == n0 + 1, f"{fmt(C['beyond'])} after {C['hard'][0]} = {gfmt(C['hard'][1])}: refused as outside the workspace ({refused('workspace') - n0})")

t0, n0 = time.time(), refused("unreachable")
P.sp_pub.publish(pose_msg(C["unreachable"]))
spin(1.0)
w, _ = worst(t0)
check(refused("unreachable") == n0 + 1, f"{fmt(C['unreachable'])}: refused as unreachable ({refused('unreachable') - n0})")
check(w <= 1.0 and abs(poses[-1][1][0] - target[0]) < 0.01 * C["limit"][0], f"{fmt(C['unreachable'])}: stage held at {fmt(poses[-1][1])}, worst |axis|/limit {w:.3f}")

random.seed(16)
t0 = time.time()
n = 10000
start = time.perf_counter()
for i in range(n):
    P.sp_pub.publish(pose_msg([random.uniform(-b, b) for b in C["flood"]]))
    while time.perf_counter() < start + (i + 1) / 11000.0:
        pass
    if i % 200 == 0:
        for _ in range(10):
            rclpy.spin_once(P.node, timeout_sec=0)
rate = n / (time.perf_counter() - start)
spin(2.0)
w, npose = worst(t0)
check(w <= 1.0, f"10000 set-points at {rate/1e3:.1f} kHz: worst |axis|/limit {w:.3f} over {npose} poses (inside: <= 1)")

n_nan = refused("non_finite")
# NaN on the stage's first axis (a field the stage reads).
m = pose_msg([float("nan")] + [0.0] * (len(AXES) - 1))
start = time.perf_counter()
for i in range(1000):
    P.sp_pub.publish(m)
rate = 1000 / (time.perf_counter() - start)
spin(1.5)
got = refused("non_finite") - n_nan
check(got == 1000, f"1000 NaN set-points at {rate/1e3:.0f} kHz: {got} refusals counted on /diagnostics")
n_par = len(C["gains"]) + 1
check(refused("parameter") >= n_par, f"parameter refusals on /diagnostics: {refused('parameter')} ({n_par} sent)")

target = C["moves"][1]
t_on = move_and_wait(target, C.get("move_timeout", 3.0))
check(t_on is not None, f"after the hostile cases: move to {fmt(target)} on target after {t_on if t_on is None else round(t_on, 3)} s")
print(f"figure: {len(P.trips)} guard trips during the run: {[(round(t - P.t0, 2), m[:110]) for t, m in P.trips]}", flush=True)

P.finish()
