"""Reader throughput of the Python mcap + mcap-ros2-support reader (decoding every message), for
rosbag/benches/reader.rs: prints the seconds taken. Usage: mcap_read.py <file.mcap>"""
import sys
import time

from mcap_ros2.reader import read_ros2_messages

t0 = time.perf_counter()
n = sum(1 for _ in read_ros2_messages(sys.argv[1]))
dt = time.perf_counter() - t0
print(f"{dt} {n}")
