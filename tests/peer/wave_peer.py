"""The trajectory node's wave generator from a real ROS 2 peer (issue 17 part 3).

Run by nodes/tests/wave_peer.rs with the planar trajectory node launched (1.24 kHz). A 2 Hz,
2 um sine table of 0.5 s, two cycles, a trigger point at 0.125 s (the sine's crest): the
events must fall on ticks 0, 155, 620, 775 and 1240 (counted by hand: 0.125 s x 1240 Hz =
155), be stamped like the set-point of their tick (the crest's set-point is 2 um), and be
spaced in time as their ticks; the finished wave resets wave_enabled. A wave of cycles = 0
runs until wave_enabled is set false and then stops publishing; the same by the services
~/wave/start and ~/wave/stop (std_srvs/Trigger), each refused by name when it has nothing to
do; enabled and wave_enabled together are refused.
"""
import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from peer_common import fail, node, spin, wait_for

NS = "/planar_3dof"
RATE = 1240.0
setpoints = {}   # stamp [ns] -> x [m]
events = []      # (stamp [ns], kind, point, cycle, tick)


def stamp_ns(h):
    return h.stamp.sec * 1_000_000_000 + h.stamp.nanosec


def on_sp(m):
    setpoints[stamp_ns(m.header)] = m.pose.position.x


def on_trig(a):
    for s in a.status:
        v = {kv.key: kv.value for kv in s.values}
        events.append((stamp_ns(a.header), v["kind"], v["point"], int(v["cycle"]), int(v["tick"])))


deep = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
node.create_subscription(PoseStamped, NS + "/setpoint", on_sp, deep)
node.create_subscription(DiagnosticArray, NS + "/wave_trigger", on_trig, deep)
tset = node.create_client(SetParameters, NS + "/trajectory/set_parameters")
tget = node.create_client(GetParameters, NS + "/trajectory/get_parameters")
if not tset.wait_for_service(timeout_sec=10):
    fail("trajectory parameter services not available")


def value(v):
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, list) and v and isinstance(v[0], str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=v)
    if isinstance(v, list):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(v))


def set_params(pairs):
    fut = tset.call_async(SetParameters.Request(parameters=[Parameter(name=n, value=value(v)) for n, v in pairs]))
    wait_for(fut.done, 10, "parameter answer")
    return fut.result().results


for r in set_params([("wave.segments", ["sine"]), ("wave.duration_s", [0.5]),
                     ("wave.amplitude", [2e-6]), ("wave.frequency_hz", [2.0]),
                     ("wave.cycles", 2), ("wave.trigger_points_s", [0.125])]):
    if not r.successful:
        fail(f"wave parameter refused: {r.reason}")
spin(0.3)
r = set_params([("wave_enabled", True)])[0]
if not r.successful:
    fail(f"wave_enabled refused: {r.reason}")
wait_for(lambda: any(e[1] == "end" for e in events), 5, "wave end event")
spin(0.3)

want = [("cycle_start", "", 0, 0), ("point", "0", 0, 155), ("cycle_start", "", 1, 620),
        ("point", "0", 1, 775), ("end", "", 1, 1240)]
got = [e[1:] for e in events]
if got != want:
    fail(f"trigger events {got}, expected {want}")
for st, kind, point, cycle, tick in events:
    if st not in setpoints:
        fail(f"{kind} event on tick {tick}: no set-point with its stamp")
crest = [setpoints[e[0]] for e in events if e[1] == "point"]
if not all(abs(x - 2e-6) < 1e-12 for x in crest):
    fail(f"set-points at the crest trigger {crest}, expected 2e-6 m")
t0 = events[0][0]
worst = max(abs((st - t0) * 1e-9 - tick / RATE) for st, _, _, _, tick in events)
print(f"trigger ticks {[e[4] for e in events]}; crest set-points {crest}; "
      f"worst |stamp - tick/rate| {worst*1e3:.2f} ms over {events[-1][4] / RATE:.3f} s", flush=True)
if worst > 0.05:
    fail(f"trigger stamps off their ticks by {worst*1e3:.1f} ms (> 50 ms)")
fut = tget.call_async(GetParameters.Request(names=["wave_enabled"]))
wait_for(fut.done, 10, "get_parameters")
if fut.result().values[0].bool_value:
    fail("wave_enabled still true after the wave finished")

def silent_after_stop(what):
    """The set-point count once in-flight ones have arrived; none may follow for 0.5 s."""
    spin(0.2)
    n = len(setpoints)
    spin(0.5)
    if len(setpoints) != n:
        fail(f"{len(setpoints) - n} set-points after {what}")
    return n


# Until stopped: cycles = 0; stop by parameter.
r = set_params([("wave.cycles", 0), ("wave_enabled", True)])
if not all(x.successful for x in r):
    fail(f"endless wave refused: {[x.reason for x in r]}")
spin(0.5)
n_running = len(setpoints)
r = set_params([("wave_enabled", False)])[0]
if not r.successful:
    fail(f"wave_enabled false refused: {r.reason}")
n_stopped = silent_after_stop("the stop")
print(f"endless wave stopped by parameter: {n_stopped} set-points in all, none after", flush=True)

# The same by the services.
srv = {k: node.create_client(Trigger, f"{NS}/trajectory/wave/{k}") for k in ("start", "stop")}
for c in srv.values():
    if not c.wait_for_service(timeout_sec=10):
        fail("wave services not available")


def trigger(kind):
    fut = srv[kind].call_async(Trigger.Request())
    wait_for(fut.done, 10, f"wave/{kind} answer")
    return fut.result()


r = trigger("stop")
if r.success or "no wave" not in r.message:
    fail(f"wave/stop with no wave playing: {r.success} {r.message!r}")
r = trigger("start")
if not r.success:
    fail(f"wave/start refused: {r.message!r}")
wait_for(lambda: len(setpoints) > n_stopped + 100, 5, "set-points after wave/start")
r = trigger("start")
if r.success or "already playing" not in r.message:
    fail(f"wave/start while playing: {r.success} {r.message!r}")
r = trigger("stop")
if not r.success:
    fail(f"wave/stop refused: {r.message!r}")
n_srv = silent_after_stop("wave/stop")
print(f"wave/start and wave/stop: {n_srv - n_stopped} set-points between them, none after", flush=True)

r = set_params([("enabled", True), ("wave_enabled", True)])
if all(x.successful for x in r):
    fail("enabled and wave_enabled together were accepted")
print("refused:", [x.reason for x in r if not x.successful][0], flush=True)
print("peer: all checks passed")
