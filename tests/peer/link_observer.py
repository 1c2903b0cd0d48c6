"""The actuator side of tests/link_faults.rs: in the namespace of the drivers and stage_sim,
logs every /planar_3dof/actuator_state the PPCA driver publishes (what it drives the stage
with) as `<arrival, CLOCK_MONOTONIC s> <header stamp s> <status,status,status>
<output,output,output [m]>` lines to the file given, until killed. The stamp is the driver's
own clock: arrival − stamp at its minimum maps it onto CLOCK_MONOTONIC, which dates each
output as the driver produced it, not as this script got round to it. Started by the test; the peer on the other side reads the file.
"""
import sys
import time

import rclpy
from rclpy.qos import qos_profile_sensor_data
from flexstage_msgs.msg import ActuatorState

out = open(sys.argv[1], "w", buffering=1)
rclpy.init()
node = rclpy.create_node("flexstage_link_observer")


def on_state(m):
    st = ",".join(str(int(s)) for s in m.status)
    o = ",".join(f"{v:.6e}" for v in m.output)
    stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    out.write(f"{time.monotonic():.6f} {stamp:.6f} {st} {o}\n")


node.create_subscription(ActuatorState, "/planar_3dof/actuator_state", on_state, qos_profile_sensor_data)
print("observer: logging actuator_state", flush=True)
while True:
    rclpy.spin_once(node, timeout_sec=0.01)
