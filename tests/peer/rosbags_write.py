"""Write a rosbag2 MCAP bag with the Python `rosbags` writer (a writer nobody here wrote), for
our reader to read back. argv: output bag directory, the msgs/msg directory.

Topics (N = 250 samples, t_k = 1.5 s + k·2 ms, header stamps = log times):
- /planar_3dof/pose        geometry_msgs/msg/PoseStamped   x = 1e-6·sin(k/10), y = 2e-6·cos(k/10), yaw = 1e-5·k
- /planar_3dof/setpoint    geometry_msgs/msg/PoseStamped   x = 1e-6·sin(k/10), y = 2e-6·cos(k/10), yaw = 1e-5·k
- /planar_3dof/joint_states sensor_msgs/msg/JointState     ppca_1 = 3e-8·k, hinge_a = −1e-4·k (every 2nd k)
- /planar_3dof/actuator_state flexstage_msgs/msg/ActuatorState  ppca_1: output 4e-8·k, sensor 3.9e-8·k, drive 0.01·k, status k % 3
- /clock                   rosgraph_msgs/msg/Clock
- /diagnostics             diagnostic_msgs/msg/DiagnosticArray  (every 50th k)
- /chatter                 std_msgs/msg/String (unknown to our reader: skipped, counted)
Prints JSON {topic: count} of what was written.
"""
import json
import math
import pathlib
import sys

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

out = pathlib.Path(sys.argv[1])
store = get_typestore(Stores.ROS2_HUMBLE)
types = {}
for f in sorted(pathlib.Path(sys.argv[2]).glob("*.msg")):
    types.update(get_types_from_msg(f.read_text(), f"flexstage_msgs/msg/{f.stem}"))
store.register(types)

T = store.types
Time = T["builtin_interfaces/msg/Time"]
Header = T["std_msgs/msg/Header"]
PoseStamped = T["geometry_msgs/msg/PoseStamped"]
Pose = T["geometry_msgs/msg/Pose"]
Point = T["geometry_msgs/msg/Point"]
Quaternion = T["geometry_msgs/msg/Quaternion"]
JointState = T["sensor_msgs/msg/JointState"]
Clock = T["rosgraph_msgs/msg/Clock"]
DiagnosticArray = T["diagnostic_msgs/msg/DiagnosticArray"]
DiagnosticStatus = T["diagnostic_msgs/msg/DiagnosticStatus"]
KeyValue = T["diagnostic_msgs/msg/KeyValue"]
String = T["std_msgs/msg/String"]
ActuatorState = T["flexstage_msgs/msg/ActuatorState"]

import numpy as np

N = 250
counts = {}
with Writer(out, version=8, storage_plugin=StoragePlugin.MCAP) as w:
    conns = {}
    for topic, ty in [
        ("/planar_3dof/pose", "geometry_msgs/msg/PoseStamped"),
        ("/planar_3dof/setpoint", "geometry_msgs/msg/PoseStamped"),
        ("/planar_3dof/joint_states", "sensor_msgs/msg/JointState"),
        ("/planar_3dof/actuator_state", "flexstage_msgs/msg/ActuatorState"),
        ("/clock", "rosgraph_msgs/msg/Clock"),
        ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
        ("/chatter", "std_msgs/msg/String"),
    ]:
        conns[topic] = (w.add_connection(topic, ty, typestore=store), ty)

    def put(topic, msg, ns):
        conn, ty = conns[topic]
        w.write(conn, ns, store.serialize_cdr(msg, ty))
        counts[topic] = counts.get(topic, 0) + 1

    for k in range(N):
        ns = 1_500_000_000 + k * 2_000_000
        stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        yaw = 1e-5 * k
        q = Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
        p = Point(x=1e-6 * math.sin(k / 10), y=2e-6 * math.cos(k / 10), z=0.0)
        for topic in ["/planar_3dof/pose", "/planar_3dof/setpoint"]:
            put(topic, PoseStamped(header=Header(stamp=stamp, frame_id="planar_3dof_home"), pose=Pose(position=p, orientation=q)), ns)
        if k % 2 == 0:
            put("/planar_3dof/joint_states", JointState(
                header=Header(stamp=stamp, frame_id=""), name=["ppca_1", "hinge_a"],
                position=np.array([3e-8 * k, -1e-4 * k]), velocity=np.array([], dtype=np.float64),
                effort=np.array([], dtype=np.float64)), ns)
        put("/planar_3dof/actuator_state", ActuatorState(
            header=Header(stamp=stamp, frame_id=""), name=["ppca_1"],
            output=np.array([4e-8 * k]), sensor=np.array([3.9e-8 * k]), drive=np.array([0.01 * k]),
            status=np.array([k % 3], dtype=np.uint8)), ns)
        put("/clock", Clock(clock=stamp), ns)
        if k % 50 == 0:
            put("/diagnostics", DiagnosticArray(header=Header(stamp=stamp, frame_id=""), status=[
                DiagnosticStatus(level=1, name="stage_sim", message=f"k={k}",
                                 hardware_id="sim", values=[KeyValue(key="k", value=str(k))])]), ns)
        put("/chatter", String(data=f"hello {k}"), ns)
print(json.dumps(counts))
