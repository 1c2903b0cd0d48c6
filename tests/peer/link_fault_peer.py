"""The user of tests/link_faults.rs, in the namespace of the controller, sensor_fusion and
kinematics; the drivers and stage_sim are across the relayed link (tests/peer/link_relay.py),
whose mode this script sets through FLEXSTAGE_LINK_CONTROL. The actuator outputs come from
the observer's log in the drivers' namespace (FLEXSTAGE_OBSERVER_LOG).

1. the stage is commanded across the link and settles;
2. the link is cut: every PPCA channel is in SAFE_STATE within 50 ms of the cut, dated at the
   driver (its stamps mapped onto CLOCK_MONOTONIC), and the outputs are held, not jumped;
3. the link is restored: discovery resumes, the outputs leave the safe state and a new
   set-point is reached, with no node restarted;
4. 10 % loss + 20 ms jitter each way: the stage stays inside its limits (PPCA outputs inside
   the stroke; the pose within the set-point guard except while the safe state ramps the drives
   towards the rest pose) and /diagnostics shows a degraded status.
"""
import os
import time

from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data
from diagnostic_msgs.msg import DiagnosticArray

from peer_common import node, spin, fail, wait_for

NS = "/planar_3dof"
CONTROL = os.environ["FLEXSTAGE_LINK_CONTROL"]
LINK_LOG = os.environ["FLEXSTAGE_LINK_LOG"]
OBSERVED = os.environ["FLEXSTAGE_OBSERVER_LOG"]
SAFE_STATE = 2
STROKE_M = 45e-6       # PPCA closed-loop stroke (params/planar_3dof.yaml)
GUARD_M = 90e-6        # set-point guard radius (docs/nodes.md)
SAFE_WITHIN_S = 0.050

poses = []   # (time.monotonic(), x, y)
diags = []   # (time.monotonic(), level, name, message)
node.create_subscription(
    PoseStamped, NS + "/pose",
    lambda m: poses.append((time.monotonic(), m.pose.position.x, m.pose.position.y)),
    qos_profile_sensor_data)
node.create_subscription(
    DiagnosticArray, "/diagnostics",
    lambda m: diags.extend((time.monotonic(), s.level[0] if isinstance(s.level, bytes) else s.level,
                            s.name, s.message) for s in m.status), 50)
sp_pub = node.create_publisher(PoseStamped, NS + "/setpoint", 10)


def set_link(mode):
    with open(CONTROL, "w") as f:
        f.write(mode + "\n")
    # The relay logs the instant the mode took effect.
    end = time.time() + 5
    while time.time() < end:
        lines = open(LINK_LOG).read().split("\n")
        for line in reversed(lines):
            if line.strip() and line.split(" ", 1)[1] == mode:
                return float(line.split()[0])
        time.sleep(0.005)
    fail(f"relay did not take mode {mode!r}")


def send(x, y):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.w = 1.0
    for _ in range(3):
        sp_pub.publish(m)
        spin(0.05)


def observed():
    rows = []
    for line in open(OBSERVED):
        w = line.split()
        if len(w) == 4:
            rows.append((float(w[0]), float(w[1]), [int(s) for s in w[2].split(",")],
                         [float(v) for v in w[3].split(",")]))
    return rows


def settled(x, y, tol, seconds, since):
    recent = [p for p in poses if p[0] > time.monotonic() - 0.5 and p[0] > since]
    # 20 poses in 0.5 s: a stream (1.24 kHz sent), even when this Python peer is starved.
    return len(recent) > 20 and all(abs(p[1] - x) < tol and abs(p[2] - y) < tol for p in recent)


def reach(x, y, seconds, what):
    t0 = time.monotonic()
    send(x, y)
    end = time.time() + seconds
    while time.time() < end:
        spin(0.2)
        if settled(x, y, 0.5e-6, 0.5, t0):
            return time.monotonic() - t0
        send(x, y)
    last = poses[-1] if poses else None
    fail(f"{what}: set-point ({x}, {y}) not reached within {seconds} s; last pose {last}")


# 1. Commanded across the link.
set_link("pass")
wait_for(lambda: len(poses) > 200, 90, "pose across the link (discovery)")
wait_for(lambda: len(observed()) > 200, 30, "actuator_state at the observer")
t = reach(10e-6, 0.0, 30, "before the cut")
print(f"peer: commanded across the link, settled in {t:.2f} s", flush=True)
spin(1.0)

# 2. Cut.
t_cut = set_link("cut")
spin(2.0)
rows = observed()
# The driver's clock onto CLOCK_MONOTONIC: the smallest arrival − stamp is the transport
# time plus the offset; the offset is what we want, the transport time (< 1 ms) errs late.
offset = min(r[0] - r[1] for r in rows)
before = [r for r in rows if r[1] + offset < t_cut]
after = [r for r in rows if r[1] + offset >= t_cut]
if not before or not after:
    fail(f"observer log has {len(before)} rows before and {len(after)} after the cut")
safe = next((r for r in after if all(s == SAFE_STATE for s in r[2])), None)
if safe is None:
    fail("no actuator_state with every channel in SAFE_STATE after the cut", after[-5:])
latency = safe[1] + offset - t_cut
held = before[-1][3]
jump = max(abs(a - b) for a, b in zip(safe[3], held))
print(f"peer: link cut -> SAFE_STATE on all 3 PPCAs after {latency * 1e3:.1f} ms at the driver "
      f"({(safe[0] - t_cut) * 1e3:.1f} ms at the observer); output step at entry {jump * 1e9:.1f} nm",
      flush=True)
if latency > SAFE_WITHIN_S:
    fail(f"safe state {latency * 1e3:.1f} ms after the cut (limit {SAFE_WITHIN_S * 1e3:.0f} ms)")
if jump > 0.5e-6:
    fail(f"safe state entered with an output step of {jump} m (should hold the last output)")

# 3. Restore: no restart, discovery resumes, the stage follows a new set-point.
t_restore = set_link("pass")
wait_for(lambda: any(p[0] > t_restore for p in poses), 60, "pose after the link came back")
t = reach(-10e-6, 5e-6, 60, "after the restore")
# The stage held the new set-point for the last 0.5 s, so the driver was commanding then. The
# observer's log may lag the driver (a Python process under load): wait until it has rows
# stamped after the settle before judging what the driver was doing in that window.
t_settled = time.monotonic()
wait_for(lambda: any(r[1] + offset > t_settled for r in observed()), 20,
         "actuator_state at the observer stamped after the settle")
rows = [r for r in observed() if r[1] + offset > t_settled - 0.5]
if not rows or any(s == SAFE_STATE for r in rows for s in r[2]):
    fail("the driver did not leave the safe state after the restore",
         [r for r in rows if SAFE_STATE in r[2]][-3:])
print(f"peer: link restored -> commanded again, settled in {t:.2f} s", flush=True)

# 4. Lossy link: 10 % loss, 20 ms jitter each way.
t_lossy = set_link("lossy 0.10 0.020")
for (x, y) in [(20e-6, 0.0), (20e-6, 20e-6), (-20e-6, 20e-6), (0.0, 0.0)]:
    send(x, y)
    spin(3.0)
t_end = time.monotonic()
set_link("pass")
lossy_poses = [p for p in poses if t_lossy < p[0] < t_end]
lossy_rows = [r for r in observed() if t_lossy < r[1] + offset < t_end]
if len(lossy_poses) < 100 or len(lossy_rows) < 100:
    fail(f"too little data under loss: {len(lossy_poses)} poses, {len(lossy_rows)} actuator states")
r_max = max((p[1] ** 2 + p[2] ** 2) ** 0.5 for p in lossy_poses)
# The safe state ramps the drives to zero, which takes the stage towards its rest pose, a
# corner of the workspace ~115 um from home (the PPCAs only push): outside the set-point
# guard by design. The guard binds the commanded stage: no pose outside it unless the driver
# was in the safe state within the hold + ramp + recovery time before it.
safe_times = [r[1] + offset for r in observed() if any(s == SAFE_STATE for s in r[2])]
safe_entries = sum(1 for a, b in zip(safe_times, safe_times[1:]) if b - a > 0.05) + bool(safe_times)
recent_safe = lambda t: any(t - 4.0 < ts <= t for ts in safe_times)
commanded = [p for p in lossy_poses if not recent_safe(p[0])]
r_cmd = max([(p[1] ** 2 + p[2] ** 2) ** 0.5 for p in commanded], default=0.0)
out_lo = min(min(r[3]) for r in lossy_rows)
out_hi = max(max(r[3]) for r in lossy_rows)
degraded = [d for d in diags if t_lossy < d[0] < t_end + 1.0 and d[1] >= 1]
names = sorted({f"{d[2]}: {d[3][:60]}" for d in degraded})
print(f"peer: lossy link: {len(lossy_poses)} poses, max radius {r_max * 1e6:.2f} um overall, "
      f"{r_cmd * 1e6:.2f} um while commanded ({len(commanded)} poses; guard {GUARD_M * 1e6:.0f} um); "
      f"{safe_entries} safe-state entries; PPCA outputs {out_lo * 1e6:.3f}..{out_hi * 1e6:.3f} um "
      f"(stroke 0..{STROKE_M * 1e6:.0f} um); {len(degraded)} degraded statuses: {names[:6]}",
      flush=True)
if r_cmd > GUARD_M:
    fail(f"the commanded stage left the guard radius under loss: {r_cmd} m")
# The SGS servo may overshoot a clamped set-point by its noise and ringing: 50 nm.
if out_lo < -50e-9 or out_hi > STROKE_M + 50e-9:
    fail(f"PPCA outputs left the stroke under loss: {out_lo}..{out_hi} m")
if not degraded:
    fail("no WARN/ERROR status on /diagnostics while the link was lossy")
t = reach(0.0, 0.0, 60, "after the lossy phase")
print(f"peer: clean link again -> settled in {t:.2f} s", flush=True)
print("peer: all checks passed", flush=True)
