"""Every `ros2 …` line of docs/interfaces.md's section "The commands users type", run with
rclpy as the ros2cli verb does it (same topic, type, YAML, values), each checked by its effect.
A line this script does not know fails the test, so the docs cannot drift from what is tested.
"""
import importlib
import math
import os
import re
import shlex
import time

import yaml
from rclpy.qos import qos_profile_sensor_data
from geometry_msgs.msg import PoseStamped
from flexstage_msgs.msg import ActuatorState
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters

from peer_common import node, spin, fail, wait_for

DOC = os.environ["FLEXSTAGE_DOC"]
text = open(DOC).read().split("## The commands users type", 1)[1]
lines = [l.strip() for block in re.findall(r"```sh\n(.*?)```", text, re.S) for l in block.splitlines()
         if l.strip().startswith("ros2 ")]
if len(lines) < 8:
    fail(f"only {len(lines)} ros2 lines in {DOC}")

poses, states = [], []
node.create_subscription(PoseStamped, "/planar_3dof/pose",
                         lambda m: poses.append((time.time(), m.pose.position.x, m.pose.position.y)),
                         qos_profile_sensor_data)
node.create_subscription(ActuatorState, "/planar_3dof/actuator_state",
                         lambda m: states.append((time.time(), list(m.status))), qos_profile_sensor_data)
wait_for(lambda: poses and states, 30, "pose and actuator_state")


def msg_type(name):
    pkg, _, cls = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), cls)


def set_fields(msg, values):
    """As rosidl_runtime_py.set_message_fields: nested dicts into nested messages, each value
    converted to the field's Python type."""
    for k, v in values.items():
        cur = getattr(msg, k)
        if hasattr(cur, "get_fields_and_field_types"):
            set_fields(cur, v)
        elif isinstance(cur, (bool, int, float, str)):
            setattr(msg, k, type(cur)(v))
        else:
            setattr(msg, k, v)


def call(cli, req, what):
    if not cli.wait_for_service(timeout_sec=20):
        fail(f"{what}: service not available")
    fut = cli.call_async(req)
    end = time.time() + 10
    while not fut.done() and time.time() < end:
        spin(0.005)
    if not fut.done():
        fail(f"{what}: no answer in 10 s")
    return fut.result()


def settle(x, y, line):
    end, err = time.time() + 15, float("inf")
    while time.time() < end:
        spin(0.5)
        sel = [p for p in poses if p[0] > time.time() - 0.3]
        if sel:
            err = math.hypot(sum(p[1] for p in sel) / len(sel) - x, sum(p[2] for p in sel) / len(sel) - y)
            if err < 50e-9:
                return err
    fail(f"{line}: pose {err*1e9:.1f} nm from ({x}, {y}) after 15 s")


def topic_pub(args, line):
    rest = [a for a in args if a != "--once"]
    topic, ty, values = rest
    m = msg_type(ty)()
    set_fields(m, yaml.safe_load(values))
    pub = node.create_publisher(type(m), topic, 10)
    wait_for(lambda: pub.get_subscription_count() > 0, 10, f"subscriber of {topic}")
    pub.publish(m)  # --once: one message to the matched subscribers
    if topic.endswith("/setpoint"):
        err = settle(m.pose.position.x, m.pose.position.y, line)
        return f"pose within {err*1e9:.1f} nm"
    return "published"


def topic_echo(args, line):
    rest = [a for a in args if a != "--once"]
    topic = rest[0]
    ty = rest[1] if len(rest) > 1 else dict(node.get_topic_names_and_types()).get(topic, [None])[0]
    if ty is None:
        fail(f"{line}: {topic} not in the graph")
    got = []
    sub = node.create_subscription(msg_type(ty), topic, got.append, qos_profile_sensor_data)
    wait_for(lambda: got, 10, f"message on {topic}")
    node.destroy_subscription(sub)
    fields = got[0].get_fields_and_field_types()
    return f"one {ty} with fields {list(fields)}"


def parse_param(value):
    v = yaml.safe_load(value)
    pv = ParameterValue()
    if isinstance(v, bool):
        pv.type, pv.bool_value = ParameterType.PARAMETER_BOOL, v
    elif isinstance(v, int):
        pv.type, pv.integer_value = ParameterType.PARAMETER_INTEGER, v
    elif isinstance(v, float):
        pv.type, pv.double_value = ParameterType.PARAMETER_DOUBLE, v
    else:
        pv.type, pv.string_value = ParameterType.PARAMETER_STRING, str(v)
    return v, pv


def param_value(node_name, name, line):
    r = call(node.create_client(GetParameters, node_name + "/get_parameters"),
             GetParameters.Request(names=[name]), line)
    v = r.values[0]
    return {ParameterType.PARAMETER_DOUBLE: v.double_value, ParameterType.PARAMETER_INTEGER: v.integer_value,
            ParameterType.PARAMETER_BOOL: v.bool_value, ParameterType.PARAMETER_STRING: v.string_value}.get(v.type)


def param(args, line):
    verb, node_name, name = args[:3]
    if verb == "get":
        v = param_value(node_name, name, line)
        if v is None:
            fail(f"{line}: parameter not set")
        return f"{name} = {v}"
    value, pv = parse_param(args[3])
    r = call(node.create_client(SetParameters, node_name + "/set_parameters"),
             SetParameters.Request(parameters=[Parameter(name=name, value=pv)]), line)
    if not r.results[0].successful:
        fail(f"{line}: refused: {r.results[0].reason}")
    if param_value(node_name, name, line) != value:
        fail(f"{line}: {name} reads back {param_value(node_name, name, line)}")
    return f"{name} now {value}"


def lifecycle(args, line):
    verb, node_name = args[:2]
    state = lambda: call(node.create_client(GetState, node_name + "/get_state"), GetState.Request(), line).current_state
    if verb == "get":
        s = state()
        return f"{s.label} [{s.id}]"
    # `ros2 lifecycle set` resolves the label among the available transitions, sends its id.
    avail = call(node.create_client(GetAvailableTransitions, node_name + "/get_available_transitions"),
                 GetAvailableTransitions.Request(), line).available_transitions
    match = [t for t in avail if t.transition.label == args[2]]
    if not match:
        fail(f"{line}: {args[2]!r} not available from {state().label}")
    t = match[0]
    r = call(node.create_client(ChangeState, node_name + "/change_state"),
             ChangeState.Request(transition=Transition(id=t.transition.id, label=t.transition.label)), line)
    goal = {"deactivate": "inactive", "activate": "active", "configure": "inactive", "cleanup": "unconfigured",
            "shutdown": "finalized"}[args[2]]
    if not r.success or state().label != goal:
        fail(f"{line}: success {r.success}, state {state().label}, expected {goal}")
    if node_name.endswith("_driver"):
        want = ActuatorState.SAFE_STATE if goal != "active" else ActuatorState.OK
        t0 = time.time()
        wait_for(lambda: any(ts > t0 and all(s == want for s in st) for ts, st in states), 5,
                 f"actuator_state all {want} after {args[2]}")
    return f"now {goal}"


for line in lines:
    a = shlex.split(line)
    if a[:3] == ["ros2", "topic", "pub"]:
        out = topic_pub(a[3:], line)
    elif a[:3] == ["ros2", "topic", "echo"]:
        out = topic_echo(a[3:], line)
    elif a[:2] == ["ros2", "param"] and a[2] in ("get", "set"):
        out = param(a[2:], line)
    elif a[:2] == ["ros2", "lifecycle"] and a[2] in ("get", "set"):
        out = lifecycle(a[2:], line)
    else:
        fail(f"docs line not exercised by this test: {line}")
    print(f"ok: {line}  ->  {out}", flush=True)
print("peer: all checks passed", flush=True)
