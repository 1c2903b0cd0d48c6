"""rclpy side of the rosbag2-like recorder test (tests/record_rosbag2.rs): publishers with
different offered QoS and types, then, after the recording, the bag read back.

publish NS N: on NS/reliable (std_msgs/String, RELIABLE), NS/best_effort (std_msgs/String,
BEST_EFFORT), NS/latched (std_msgs/String, RELIABLE + TRANSIENT_LOCAL), NS/overridden
(std_msgs/String, RELIABLE; the test's override file asks BEST_EFFORT depth 3), NS/twist
(geometry_msgs/Twist), NS/int (std_msgs/Int32) and NS/excluded (std_msgs/String); waits for
the recorder's readers, reports the reliability/durability they request (from the ROS graph)
and whether NS/excluded was subscribed, publishes N of each.
read BAG: JSON of what Python mcap (+ mcap-ros2-support) and rosbags find in the bag."""
import json
import sys
import time

mode = sys.argv[1]

if mode == "read":
    from pathlib import Path
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    bag = Path(sys.argv[2])
    out = {"mcap": {}, "rosbags": {}, "meta": {}}
    factory = DecoderFactory()
    for path in sorted(bag.glob("*.mcap")):
        with open(path, "rb") as f:
            r = make_reader(f)
            for schema, channel, message in r.iter_messages():
                t = out["mcap"].setdefault(channel.topic, {"count": 0, "values": []})
                out["meta"][channel.topic] = {
                    "type": schema.name,
                    "schema": schema.data.decode(),
                    "hash": channel.metadata.get("topic_type_hash", ""),
                    "qos": channel.metadata.get("offered_qos_profiles", ""),
                }
                t["count"] += 1
                if schema.data:
                    m = factory.decoder_for("cdr", schema)(message.data)
                    v = m.data if hasattr(m, "data") else m.linear.x
                else:  # raw CDR: header, int32 little endian
                    v = int.from_bytes(message.data[4:8], "little", signed=True)
                t["values"].append(v)
    try:
        with AnyReader([bag]) as r:
            for conn, _, raw in r.messages():
                t = out["rosbags"].setdefault(conn.topic, {"count": 0, "values": []})
                t["count"] += 1
                if out["meta"][conn.topic]["schema"] == "":  # raw CDR, as above
                    t["values"].append(int.from_bytes(raw[4:8], "little", signed=True))
                    continue
                m = r.deserialize(raw, conn.msgtype)
                t["values"].append(m.data if hasattr(m, "data") else m.linear.x)
    except Exception as e:
        out["rosbags_error"] = f"{type(e).__name__}: {e}"
    print(json.dumps(out))
    sys.exit(0)

from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy
from std_msgs.msg import String, Int32
from geometry_msgs.msg import Twist

from peer_common import node, spin, wait_for

ns, n = sys.argv[2], int(sys.argv[3])
rel = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
be = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
pubs = {
    "reliable": (node.create_publisher(String, f"{ns}/reliable", rel), String),
    "best_effort": (node.create_publisher(String, f"{ns}/best_effort", be), String),
    "latched": (node.create_publisher(String, f"{ns}/latched", latched), String),
    "overridden": (node.create_publisher(String, f"{ns}/overridden", rel), String),
    "twist": (node.create_publisher(Twist, f"{ns}/twist", rel), Twist),
    "int": (node.create_publisher(Int32, f"{ns}/int", rel), Int32),
}
excluded = node.create_publisher(String, f"{ns}/excluded", rel)
wait_for(lambda: all(p.get_subscription_count() > 0 for p, _ in pubs.values()), 30,
         "recorder subscriptions")
spin(1.0)
readers = {}
for k in pubs:
    infos = node.get_subscriptions_info_by_topic(f"{ns}/{k}")
    readers[k] = [(i.qos_profile.reliability.name, i.qos_profile.durability.name,
                   i.qos_profile.depth) for i in infos]
for i in range(n):
    for k, (p, ty) in pubs.items():
        m = ty()
        if ty is String:
            m.data = f"{k} {i}"
        elif ty is Twist:
            m.linear.x = 0.5 * i
        else:
            m.data = -7 * i
        p.publish(m)
    excluded.publish(String(data="x"))
    t = time.time() + 0.004
    while time.time() < t:
        rclpy_spin = spin(0.001)
spin(1.5)  # reliable writers: let the last samples be acknowledged
print(json.dumps({"published": n, "readers": readers,
                  "excluded_subscribers": excluded.get_subscription_count()}), flush=True)
