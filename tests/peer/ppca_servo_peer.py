"""The PPCA driver's servo switch (PI's SVO) from a real ROS 2 peer (issue 14 part 5).

Run by nodes/tests/servo_peer.rs with ppca_driver alone, started with servo:=false. The peer
commands all three PPCAs to 20 um (after 0.5 s at 0) and reads actuator_state's output (the
stack's displacement). Open loop, on the datasheet scale (45 um <-> 100 V), the stack's
hysteresis, its 10 % gain reserve and its creep reach the output: it is off the command by more
than 0.2 um (1 %) and still creeping (> 0.05 um between 0.3 s and 1.5 s after the step). Then
servo:=true live: the SGS loop brings it to within 0.05 um of the command and holds
it (< 0.02 um of drift over 0.5 s). A live change of any other parameter is refused by name.
"""
import time

from flexstage_msgs.msg import ActuatorCommand, ActuatorState
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import qos_profile_sensor_data

from peer_common import fail, node, spin, wait_for

NS = "/planar_3dof"
TARGET = 20e-6
states = []   # (wall time [s], output of ppca_1 [m])
node.create_subscription(ActuatorState, NS + "/actuator_state",
                         lambda m: states.append((time.time(), m.output[0])), qos_profile_sensor_data)
pub = node.create_publisher(ActuatorCommand, NS + "/actuator_command", 10)
setp = node.create_client(SetParameters, NS + "/ppca_driver/set_parameters")
if not setp.wait_for_service(timeout_sec=20):
    fail("ppca_driver parameter service not available")
wait_for(lambda: len(states) > 100, 20, "actuator_state")


def command(x, seconds):
    """Publish x [m] to the three PPCAs at 200 Hz for `seconds`."""
    end = time.time() + seconds
    while time.time() < end:
        m = ActuatorCommand()
        m.header.stamp = node.get_clock().now().to_msg()
        m.name = [f"ppca_{i}" for i in (1, 2, 3)]
        m.setpoint = [x] * 3
        pub.publish(m)
        spin(0.005)


def at(t):
    """ppca_1's output at wall time t (the last state before it)."""
    before = [o for (s, o) in states if s <= t]
    return before[-1] if before else float("nan")


def set_param(name, value):
    fut = setp.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=value)]))
    wait_for(fut.done, 10, f"answer to {name}")
    return fut.result().results[0]


command(0.0, 0.5)
t_step = time.time()
command(TARGET, 1.5)
early, late = at(t_step + 0.3), at(t_step + 1.5)
print(f"open loop: output {early * 1e6:.3f} um at +0.3 s, {late * 1e6:.3f} um at +1.5 s "
      f"(command {TARGET * 1e6} um)", flush=True)
if not abs(late - TARGET) > 0.2e-6:
    fail(f"open loop: output {late * 1e6:.3f} um is within 0.2 um of the command")
if not abs(late - early) > 0.05e-6:
    fail(f"open loop: no creep ({(late - early) * 1e9:.1f} nm in 1.2 s)")

r = set_param("servo", ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=True))
if not r.successful:
    fail(f"servo:=true refused: {r.reason}")
t_on = time.time()
command(TARGET, 1.5)
a, b = at(t_on + 1.0), at(t_on + 1.5)
print(f"servo on: output {a * 1e6:.4f} um at +1.0 s, {b * 1e6:.4f} um at +1.5 s", flush=True)
if not (abs(b - TARGET) < 0.05e-6 and abs(b - a) < 0.02e-6):
    fail(f"servo on: output {b * 1e6:.4f} um (drift {(b - a) * 1e9:.1f} nm), command 20 um")

r = set_param("watchdog_periods", ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=50))
if r.successful or "only servo" not in r.reason:
    fail(f"a live hardware parameter was not refused by name: {r.successful} {r.reason!r}")
print("refused:", r.reason, flush=True)
print("peer: all checks passed")
