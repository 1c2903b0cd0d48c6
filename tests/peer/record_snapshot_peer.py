"""rclpy side of the recorder's snapshot-mode test (tests/record_rosbag2.rs).

publish NS SECONDS: std_msgs/String "<i>" on NS/data at 200 Hz; after SECONDS, calls the
recorder's NS/recorder/snapshot (std_srvs/srv/Trigger), notes the last index published before
the call, then publishes 0.5 s more (those must not be in the snapshot).
read BAG: per message index, log time [ns] and CDR size [bytes] from Python mcap (+ decoded
by mcap-ros2-support), and the indices rosbags reads."""
import json
import sys
import time

if sys.argv[1] == "read":
    from pathlib import Path
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    bag = Path(sys.argv[2])
    out = {"mcap": [], "rosbags": []}
    for path in sorted(bag.glob("*.mcap")):
        with open(path, "rb") as f:
            for _, _, msg, decoded in make_reader(
                    f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
                out["mcap"].append([int(decoded.data), msg.log_time, len(msg.data)])
    with AnyReader([bag]) as r:
        for conn, _, raw in r.messages():
            out["rosbags"].append(int(r.deserialize(raw, conn.msgtype).data))
    print(json.dumps(out))
    sys.exit(0)

from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from std_srvs.srv import Trigger

from peer_common import node, spin, wait_for, fail

ns, seconds = sys.argv[2], float(sys.argv[3])
pub = node.create_publisher(String, f"{ns}/data",
                            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
client = node.create_client(Trigger, f"{ns}/recorder/snapshot")
wait_for(lambda: pub.get_subscription_count() > 0, 30, "recorder subscription")
wait_for(lambda: client.service_is_ready(), 30, "snapshot service")
spin(0.5)
i, t0 = 0, time.time()


def publish_until(end):
    global i
    while time.time() < end:
        pub.publish(String(data=str(i)))
        i += 1
        next_t = t0 + i / 200.0
        while time.time() < next_t:
            spin(0.0005)


publish_until(t0 + seconds)
spin(0.3)  # reliable: the last samples reach the recorder's buffer before the call
last = i - 1
future = client.call_async(Trigger.Request())
wait_for(lambda: future.done(), 20, "snapshot response")
r = future.result()
publish_until(time.time() + 0.5)
spin(0.5)
print(json.dumps({"last_before_call": last, "success": r.success, "message": r.message}),
      flush=True)
