"""Read a recorded bag with two readers nobody here wrote and check every message against the
known values record_publisher.py sent. Args: bag_dir [stream].
- full: rosbags (directory form, every file metadata.yaml lists) and mcap + mcap-ros2-support
  (summary-based reader, every .mcap file).
- stream: a bag whose recorder was killed: mcap's non-seeking streaming reader over each
  .mcap file, stopping at the truncated tail.
Prints JSON: per reader, per topic: count, indices seen, mismatches (messages whose values do
not equal the function of their index)."""
import json
import pathlib
import sys

from mcap.reader import NonSeekingReader, make_reader
from mcap_ros2.decoder import DecoderFactory

bag = pathlib.Path(sys.argv[1])
stream = len(sys.argv) > 2 and sys.argv[2] == "stream"


def check(topic, m):
    """(index, ok) of one message."""
    if topic.endswith("setpoint"):
        i = m.header.stamp.sec
        ok = (m.header.stamp.nanosec == 1000 * i and m.header.frame_id == "home"
              and m.pose.position.x == i * 1e-6 and m.pose.position.y == -i * 2e-7
              and m.pose.orientation.w == 1.0)
    else:
        i = m.header.stamp.sec
        ok = (list(m.name) == ["j1", "j2"] and list(m.position) == [0.5 * i, -1.0 * i]
              and list(m.velocity) == [0.25 * i])
    return i, ok


def add(out, topic, m):
    d = out.setdefault(topic, {"count": 0, "mismatches": 0, "min": None, "max": None, "distinct": 0, "seen": set()})
    i, ok = check(topic, m)
    d["count"] += 1
    d["mismatches"] += 0 if ok else 1
    d["seen"].add(i)
    d["min"] = i if d["min"] is None else min(d["min"], i)
    d["max"] = i if d["max"] is None else max(d["max"], i)


def finish(out):
    for d in out.values():
        d["distinct"] = len(d.pop("seen"))
    return out


result = {"files": sorted(p.name for p in bag.glob("*.mcap"))}
if not stream:
    from rosbags.highlevel import AnyReader
    rb = {}
    with AnyReader([bag]) as r:
        for conn, t, raw in r.messages():
            add(rb, conn.topic, r.deserialize(raw, conn.msgtype))
    result["rosbags"] = finish(rb)

mc, errors, profiles, qos = {}, [], set(), {}
for path in sorted(bag.glob("*.mcap")):
    with open(path, "rb") as f:
        reader = (NonSeekingReader(f, decoder_factories=[DecoderFactory()]) if stream
                  else make_reader(f, decoder_factories=[DecoderFactory()]))
        try:
            if not stream:
                profiles.add(reader.get_header().profile)
            for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=not stream):
                qos[channel.topic] = ("offered_qos_profiles" in channel.metadata
                                      and "topic_type_hash" in channel.metadata
                                      and schema.encoding == "ros2msg" and channel.message_encoding == "cdr")
                add(mc, channel.topic, decoded)
        except Exception as e:  # the truncated tail of a killed recording
            errors.append(f"{path.name}: {type(e).__name__}: {e}"[:200])
result["mcap"] = finish(mc)
result["mcap_errors"] = errors
result["profiles"] = sorted(profiles)
result["channel_metadata_ok"] = qos
print(json.dumps(result))
