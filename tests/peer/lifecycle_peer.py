"""Managed nodes (REP-2006) driven the way `ros2 lifecycle` does it: lifecycle_msgs service
clients from rclpy against the planar set, ppca_driver and controller started with --managed.

Checks: both start unconfigured with the driver in its safe state; the five services and
transition_event behave as rclcpp_lifecycle's (states, available transitions, graph, refused
transitions, labels); configure → activate brings the loop up and the stage to a set-point;
deactivating the driver puts actuator_state into SAFE_STATE within 50 ms, and so does
deactivating the controller (through the driver's watchdog); cleanup and shutdown end in
finalized.
"""
import math
import time

from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from lifecycle_msgs.msg import State, Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
from flexstage_msgs.msg import ActuatorState

from peer_common import node, spin, fail, wait_for

NS = "/planar_3dof"
NODES = ["ppca_driver", "controller"]
states, poses, events = [], [], {n: [] for n in NODES}
# (driver's stamp [s, system clock], status): when the driver produced each state, whatever
# this Python process's lag in taking it.
stamped = []


def on_state(m):
    states.append((time.time(), list(m.status)))
    stamped.append((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, list(m.status)))


node.create_subscription(ActuatorState, NS + "/actuator_state", on_state, qos_profile_sensor_data)
node.create_subscription(PoseStamped, NS + "/pose",
                         lambda m: poses.append((time.time(), m.pose.position.x, m.pose.position.y)),
                         qos_profile_sensor_data)
for n in NODES:
    node.create_subscription(TransitionEvent, f"{NS}/{n}/transition_event",
                             lambda m, n=n: events[n].append(m), 10)
sp_pub = node.create_publisher(PoseStamped, NS + "/setpoint", 10)
clients = {}
for n in NODES:
    clients[n] = {
        "change_state": node.create_client(ChangeState, f"{NS}/{n}/change_state"),
        "get_state": node.create_client(GetState, f"{NS}/{n}/get_state"),
        "get_available_states": node.create_client(GetAvailableStates, f"{NS}/{n}/get_available_states"),
        "get_available_transitions": node.create_client(GetAvailableTransitions, f"{NS}/{n}/get_available_transitions"),
        "get_transition_graph": node.create_client(GetAvailableTransitions, f"{NS}/{n}/get_transition_graph"),
    }
    for s, c in clients[n].items():
        if not c.wait_for_service(timeout_sec=30):
            fail(f"{NS}/{n}/{s} not available")


def call(n, service, req, seconds=10):
    fut = clients[n][service].call_async(req)
    end = time.time() + seconds
    while not fut.done() and time.time() < end:
        spin(0.002)
    if not fut.done():
        fail(f"{n}/{service}: no answer within {seconds} s")
    return fut.result()


def state_of(n):
    return call(n, "get_state", GetState.Request()).current_state


def change(n, tid=0, label=""):
    req = ChangeState.Request()
    req.transition.id, req.transition.label = tid, label
    return call(n, "change_state", req).success


def expect_state(n, sid, label):
    s = state_of(n)
    if (s.id, s.label) != (sid, label):
        fail(f"{n} is in state ({s.id}, {s.label!r}), expected ({sid}, {label!r})")


def status_since(t0):
    return [st for t, st in states if t >= t0]


# 1. both managed nodes start unconfigured; the driver holds its safe state
wait_for(lambda: len(states) > 50, 30, "actuator_state")
for n in NODES:
    expect_state(n, State.PRIMARY_STATE_UNCONFIGURED, "unconfigured")
spin(0.3)
if any(s != ActuatorState.SAFE_STATE for st in status_since(time.time() - 0.2) for s in st):
    fail(f"unconfigured driver not in its safe state: {states[-1]}")
print("ok: ppca_driver and controller start unconfigured, actuators in SAFE_STATE", flush=True)

# 2. the introspection services
avail = call("ppca_driver", "get_available_states", GetAvailableStates.Request()).available_states
labels = {s.id: s.label for s in avail}
want = {0: "unknown", 1: "unconfigured", 2: "inactive", 3: "active", 4: "finalized", 10: "configuring",
        11: "cleaningup", 12: "shuttingdown", 13: "activating", 14: "deactivating", 15: "errorprocessing"}
if labels != want:
    fail(f"get_available_states: {labels}")
tr = call("ppca_driver", "get_available_transitions", GetAvailableTransitions.Request()).available_transitions
got = sorted((t.transition.id, t.transition.label, t.goal_state.label) for t in tr)
if got != [(1, "configure", "configuring"), (5, "shutdown", "shuttingdown")]:
    fail(f"get_available_transitions from unconfigured: {got}")
# get_transition_graph is checked from Rust (nodes/tests/lifecycle_graph.rs): its 1.8 kB answer
# leaves RustDDS as DATA_FRAG, which this Fast DDS client does not deliver (docs/interfaces.md).
if change("ppca_driver", Transition.TRANSITION_ACTIVATE):
    fail("activate from unconfigured was accepted")
expect_state("ppca_driver", 1, "unconfigured")
print("ok: states, available transitions; activate from unconfigured refused", flush=True)

# 3. configure both (by id), then activate the driver, then the controller (by label)
for n in NODES:
    if not change(n, Transition.TRANSITION_CONFIGURE):
        fail(f"configure {n} refused")
    expect_state(n, 2, "inactive")
wait_for(lambda: all(len(events[n]) >= 2 for n in NODES), 5, "transition_event after configure")
e = [(m.transition.id, m.start_state.label, m.goal_state.label) for m in events["ppca_driver"][:2]]
if e != [(1, "unconfigured", "configuring"), (10, "configuring", "inactive")]:
    fail(f"transition_event of configure: {e}")
t0 = time.time()
spin(0.3)
if any(s != ActuatorState.SAFE_STATE for st in status_since(t0 + 0.1) for s in st):
    fail("inactive driver left its safe state")
for n in NODES:
    if not change(n, label="activate"):
        fail(f"activate {n} refused")
    expect_state(n, 3, "active")
print("ok: configured (inactive, still SAFE_STATE), then driver and controller activated", flush=True)


def send(x, y):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y, m.pose.orientation.w = x, y, 1.0
    for _ in range(3):
        sp_pub.publish(m)
        spin(0.02)


def settle(x, y, seconds=8.0):
    end = time.time() + seconds
    err = float("inf")
    while time.time() < end:
        spin(0.5)
        sel = [p for p in poses if p[0] > time.time() - 0.4]
        if sel:
            mx, my = sum(p[1] for p in sel) / len(sel), sum(p[2] for p in sel) / len(sel)
            err = math.hypot(mx - x, my - y)
            if err < 50e-9:
                return err
    fail(f"pose did not settle within 50 nm of ({x}, {y}) in {seconds} s (last error {err*1e9:.1f} nm)")


send(8e-6, 4e-6)
err = settle(8e-6, 4e-6)
if any(s != ActuatorState.OK for st in status_since(time.time() - 0.3) for s in st):
    fail(f"active driver status {states[-1]}")
print(f"ok: active loop reaches (8, 4) um within {err*1e9:.1f} nm, driver status OK", flush=True)


def safe_latency(n):
    """Deactivate `n`; seconds from the request to the first all-SAFE_STATE actuator_state,
    dated by the driver's stamp (the driver and this peer share the system clock)."""
    t0 = time.time()
    fut = clients[n]["change_state"].call_async(ChangeState.Request(transition=Transition(id=4)))
    end = t0 + 5
    while time.time() < end:
        spin(0.001)
        safe = [t for t, st in stamped if t >= t0 and all(s == ActuatorState.SAFE_STATE for s in st)]
        if safe and fut.done():
            if not fut.result().success:
                fail(f"deactivate {n} refused")
            return safe[0] - t0
    fail(f"no SAFE_STATE within 5 s of deactivating {n}")


# 4. deactivate → safe state at the actuator output within 50 ms
lat = safe_latency("ppca_driver")
if lat > 0.050:
    fail(f"driver deactivated: SAFE_STATE after {lat*1e3:.1f} ms (> 50 ms)")
expect_state("ppca_driver", 2, "inactive")
print(f"ok: deactivate ppca_driver -> SAFE_STATE on actuator_state after {lat*1e3:.1f} ms", flush=True)
if not change("ppca_driver", label="activate"):
    fail("re-activate ppca_driver refused")
wait_for(lambda: any(all(s == ActuatorState.OK for s in st) for t, st in states[-20:]), 5, "OK status after re-activation")
err = settle(8e-6, 4e-6)
lat = safe_latency("controller")
if lat > 0.050:
    fail(f"controller deactivated: SAFE_STATE after {lat*1e3:.1f} ms (> 50 ms)")
print(f"ok: re-activated driver settles again ({err*1e9:.1f} nm); deactivate controller -> SAFE_STATE after {lat*1e3:.1f} ms",
      flush=True)

# 5. back down: cleanup, shutdown (by label, as `ros2 lifecycle set` resolves it) → finalized
if not change("controller", Transition.TRANSITION_CLEANUP):
    fail("cleanup controller refused")
expect_state("controller", 1, "unconfigured")
if not change("controller", label="shutdown") or not change("ppca_driver", label="shutdown"):
    fail("shutdown refused")
for n in NODES:
    expect_state(n, 4, "finalized")
wait_for(lambda: any(m.goal_state.id == 4 for m in events["controller"]), 5, "transition_event into finalized")
print("ok: cleanup -> unconfigured, shutdown -> finalized", flush=True)
print("peer: all checks passed", flush=True)
