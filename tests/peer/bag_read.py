"""Read a flexstage bag with two readers nobody here wrote: rosbags (rosbag2 directory) and
mcap + mcap-ros2-support (the .mcap file). Prints JSON: per reader, per topic, the count and
the first and last decoded values of a chosen field."""
import json
import pathlib
import sys

from rosbags.highlevel import AnyReader
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

bag = pathlib.Path(sys.argv[1])


def value(topic, msg):
    if topic.endswith("actuator_command"):
        return [float(v) for v in msg.setpoint]
    if topic.endswith("sensors"):
        return [float(v) for v in msg.value] + list(msg.name)
    return [msg.pose.position.x, msg.pose.position.y, msg.header.stamp.sec, msg.header.stamp.nanosec]


out = {"rosbags": {}, "mcap": {}}
with AnyReader([bag]) as r:
    for conn, t, raw in r.messages():
        m = r.deserialize(raw, conn.msgtype)
        d = out["rosbags"].setdefault(conn.topic, {"count": 0, "type": conn.msgtype})
        d["count"] += 1
        d.setdefault("first", value(conn.topic, m))
        d["last"] = value(conn.topic, m)
        d["last_time_ns"] = t
    out["rosbags_custom"] = sorted((r.metadata or {}).keys()) if hasattr(r, "metadata") else []

mcap_file = next(bag.glob("*.mcap"))
with open(mcap_file, "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    out["profile"] = reader.get_header().profile
    for schema, channel, message, decoded in reader.iter_decoded_messages():
        d = out["mcap"].setdefault(channel.topic, {"count": 0, "type": schema.name, "encoding": schema.encoding, "qos": "offered_qos_profiles" in channel.metadata})
        d["count"] += 1
        d.setdefault("first", value(channel.topic, decoded))
        d["last"] = value(channel.topic, decoded)
    out["metadata_records"] = [m.name for m in reader.iter_metadata()]
print(json.dumps(out))
