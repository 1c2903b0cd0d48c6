"""The peer of benches/writer.rs: Python `mcap`'s writer (ros2 profile, zstd chunks of the same
size) writing the same messages. Args: payload_file count out_file chunk_size.
Prints the seconds spent writing (after imports and payload loading)."""
import sys
import time

from mcap.writer import CompressionType, Writer

payload = bytearray(open(sys.argv[1], "rb").read())
n, out, chunk = int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
t0 = time.perf_counter()
with open(out, "wb") as f:
    w = Writer(f, chunk_size=chunk, compression=CompressionType.ZSTD)
    w.start(profile="ros2", library="python-mcap bench")
    s = w.register_schema("std_msgs/msg/ByteMultiArray", "ros2msg", b"uint8[] data\n")
    c = w.register_channel("/bench", "cdr", s, {"offered_qos_profiles": "", "topic_type_hash": ""})
    for i in range(n):
        payload[4:12] = i.to_bytes(8, "little")
        w.add_message(c, log_time=i * 1000, data=bytes(payload), publish_time=i * 1000)
    w.finish()
print(time.perf_counter() - t0)
