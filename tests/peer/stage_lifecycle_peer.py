"""The managed driver and controller of one stage (FLEXSTAGE_NS, FLEXSTAGE_DRIVER), driven
through lifecycle_msgs service clients: unconfigured with the actuators in SAFE_STATE, then
configure both, activate the driver, then the controller: the driver leaves its safe state;
deactivating the driver puts actuator_state into SAFE_STATE within 50 ms; re-activated, it
leaves it again; deactivating the controller brings the safe state back through the driver's
watchdog.
"""
import os
import time

from rclpy.qos import qos_profile_sensor_data
from flexstage_msgs.msg import ActuatorState
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState

from peer_common import node, spin, fail, wait_for

NS, DRIVER = os.environ["FLEXSTAGE_NS"], os.environ["FLEXSTAGE_DRIVER"]
NODES = [DRIVER, "controller"]
# (driver's stamp [s, system clock], status): dated when the driver produced each state, not
# when this Python process got round to it (the latencies below are the driver's).
states = []
node.create_subscription(
    ActuatorState, NS + "/actuator_state",
    lambda m: states.append((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, list(m.status))),
    qos_profile_sensor_data)
cli = {(n, s): node.create_client(ty, f"{NS}/{n}/{s}") for n in NODES
       for s, ty in [("change_state", ChangeState), ("get_state", GetState)]}


def call(n, s, req):
    c = cli[(n, s)]
    if not c.wait_for_service(timeout_sec=30):
        fail(f"{NS}/{n}/{s} not available")
    fut = c.call_async(req)
    end = time.time() + 10
    while not fut.done() and time.time() < end:
        spin(0.001)
    if not fut.done():
        fail(f"{n}/{s}: no answer in 10 s")
    return fut.result()


def change(n, tid):
    if not call(n, "change_state", ChangeState.Request(transition=Transition(id=tid))).success:
        fail(f"{n}: transition {tid} refused")


def all_safe(st):
    return all(s == ActuatorState.SAFE_STATE for s in st)


def first_since(t0, cond, seconds, what):
    end = t0 + seconds
    while time.time() < end:
        hit = [t for t, st in states if t >= t0 and cond(st)]
        if hit:
            return hit[0] - t0
        spin(0.001)
    fail(f"no {what} within {seconds} s")


wait_for(lambda: len(states) > 20, 40, f"{NS}/actuator_state")
for n in NODES:
    s = call(n, "get_state", GetState.Request()).current_state
    if s.label != "unconfigured":
        fail(f"{n} starts {s.label}")
if not all_safe(states[-1][1]):
    fail(f"unconfigured {DRIVER} status {states[-1][1]}")
for n in NODES:
    change(n, Transition.TRANSITION_CONFIGURE)
for n in NODES:
    change(n, Transition.TRANSITION_ACTIVATE)
t0 = time.time()
dt = first_since(t0, lambda st: not any(s == ActuatorState.SAFE_STATE for s in st), 10, "status out of SAFE_STATE")
print(f"ok: {DRIVER} and controller configured and activated; safe state left after {dt*1e3:.0f} ms", flush=True)
spin(1.0)
t0 = time.time()
change(DRIVER, Transition.TRANSITION_DEACTIVATE)
lat = first_since(t0, all_safe, 5, "SAFE_STATE after deactivate")
if lat > 0.050:
    fail(f"{DRIVER} deactivated: SAFE_STATE after {lat*1e3:.1f} ms (> 50 ms)")
print(f"ok: deactivate {DRIVER} -> SAFE_STATE after {lat*1e3:.1f} ms", flush=True)
t0 = time.time()
change(DRIVER, Transition.TRANSITION_ACTIVATE)
first_since(t0, lambda st: not any(s == ActuatorState.SAFE_STATE for s in st), 10, "status out of SAFE_STATE")
spin(1.0)
t0 = time.time()
change("controller", Transition.TRANSITION_DEACTIVATE)
lat = first_since(t0, all_safe, 5, "SAFE_STATE after deactivating the controller")
print(f"ok: deactivate controller -> {DRIVER} SAFE_STATE after {lat*1e3:.1f} ms (its watchdog)", flush=True)
print("peer: all checks passed", flush=True)
