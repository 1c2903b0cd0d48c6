"""A lossy, jittering Ethernet relay between two interfaces of one network namespace (the
kernel here has no `tc netem`): every frame that arrives on one side is sent out of the other,
dropped with probability LOSS and delayed by a uniform 0..JITTER s (so frames reorder, as with
netem's jitter). It is the only path between the two namespaces of tests/link_faults.rs, so
the DDS traffic (multicast discovery included) and ARP cross it unchanged.

    link_relay.py IFACE_A IFACE_B CONTROL_FILE LOG_FILE

CONTROL_FILE holds the mode, re-read when it changes: `pass`, `cut` (every frame dropped,
the queue too) or `lossy LOSS JITTER_S`. LOG_FILE gets `<CLOCK_MONOTONIC s> <mode>` when a mode
takes effect, so the test knows the instant the link was cut. Runs until killed.
"""
import heapq
import os
import random
import select
import socket
import sys
import time

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4
RELAY_RT_PRIORITY = 30

a_name, b_name, control, log_path = sys.argv[1:5]
# The relay stands for a network link, which the nodes' loops cannot preempt: they run under
# SCHED_FIFO (FLEXSTAGE_RT_PRIORITY, default 10), so the relay runs above them. At normal
# priority a busy 2-core machine delayed frames by > 20 ms and tripped the drivers' watchdog
# while the link was up.
try:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(RELAY_RT_PRIORITY))
except PermissionError:
    print("link_relay: SCHED_FIFO not permitted; relaying at normal priority", flush=True)
socks = {}
for name in (a_name, b_name):
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.bind((name, 0))
    s.setblocking(False)
    socks[name] = s
other = {a_name: socks[b_name], b_name: socks[a_name]}
by_fd = {s.fileno(): n for n, s in socks.items()}
rng = random.Random(16)
mode, loss, jitter = "pass", 0.0, 0.0
mtime = None
queue = []  # (due, seq, out socket, frame)
seq = 0
log = open(log_path, "a", buffering=1)


def no_udp_checksum(frame):
    """veth leaves the UDP checksum to an offload that never happens once a frame is relayed
    by a packet socket: IPv4 UDP may carry checksum 0 (none), which the receiver accepts."""
    if len(frame) >= 42 and frame[12:14] == b"\x08\x00" and frame[23] == 17:
        ihl = (frame[14] & 0x0F) * 4
        at = 14 + ihl + 6
        if len(frame) >= at + 2:
            frame = frame[:at] + b"\x00\x00" + frame[at + 2:]
    return frame


def read_mode():
    global mode, loss, jitter, mtime, queue
    try:
        m = os.stat(control).st_mtime_ns
    except FileNotFoundError:
        return
    if m == mtime:
        return
    mtime = m
    words = open(control).read().split()
    if not words:
        return
    if words[0] == "lossy":
        mode, loss, jitter = "lossy", float(words[1]), float(words[2])
    elif words[0] in ("pass", "cut"):
        mode, loss, jitter = words[0], 0.0, 0.0
    else:
        return
    if mode == "cut":
        queue = []
    log.write(f"{time.monotonic():.6f} {' '.join(words)}\n")


while True:
    read_mode()
    timeout = 0.001
    if queue:
        timeout = max(0.0, min(timeout, queue[0][0] - time.monotonic()))
    ready, _, _ = select.select(list(socks.values()), [], [], timeout)
    for s in ready:
        while True:
            try:
                frame, addr = s.recvfrom(65535)
            except BlockingIOError:
                break
            if addr[2] == PACKET_OUTGOING:
                continue  # our own transmission seen on the way out
            if mode == "cut" or (mode == "lossy" and rng.random() < loss):
                continue
            out = other[by_fd[s.fileno()]]
            frame = no_udp_checksum(frame)
            if mode == "lossy" and jitter > 0.0:
                seq += 1
                heapq.heappush(queue, (time.monotonic() + rng.uniform(0.0, jitter), seq, out, frame))
            else:
                try:
                    out.send(frame)
                except OSError:
                    pass
    now = time.monotonic()
    while queue and queue[0][0] <= now:
        _, _, out, frame = heapq.heappop(queue)
        try:
            out.send(frame)
        except OSError:
            pass
