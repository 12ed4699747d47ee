"""`atb-neck record -o DIR [TOPICS | --all]`: record to rosbag2 MCAP, crash-safe.

Raw subscriptions (CDR bytes written as received, header.stamp kept), message log time =
receipt time. A subscription matches its publishers' reliability (reliable when they all offer
it, else best-effort), so nothing is refused; a reliable one keeps every sample (KEEP_ALL)
however far behind the recorder falls. Refuses to overwrite.

Crash safety (issue 14): every ``FLUSH_S`` the open MCAP chunk goes to disk as a whole chunk
(and before each new topic), and metadata.yaml is written at start and refreshed every
``METADATA_S`` (fsync'ed then), so a recorder killed without warning loses at most the last
0.5 s, and ``atb-neck reindex DIR`` (or any reader, with a warning) recovers the rest. SIGINT or
SIGTERM drains what DDS has already delivered (until ``QUIET_S`` pass without a message, at
most ``DRAIN_S``), then closes the bag. A disk error is one line naming what to do, exit 2.
"""

from __future__ import annotations

import signal
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from .. import bagio
from ..errors import UserError
from . import isolation
from .conversions import msg_class

FLUSH_S = 0.25
METADATA_S = 0.5
QUIET_S, DRAIN_S = 0.3, 3.0
SKIP = ("/rosout", "/parameter_events")


def _qos_for(node, topic):
    infos = node.get_publishers_info_by_topic(topic)
    reliable = bool(infos) and all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                                   for i in infos)
    if reliable:
        return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                          history=HistoryPolicy.KEEP_ALL)
    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)


def record(out, topics=None, all_topics=False, log=print):
    writer = bagio.BagWriter(out, atomic=False)      # refuses an existing path
    node = rclpy.create_node("atb_neck_recorder")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    subs, counts = {}, {}
    state = {"stop": False, "last_msg": time.monotonic(), "dirty": False}

    def on_signal(*_):
        state["stop"] = True
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    def discover():
        for name, types in node.get_topic_names_and_types():
            if name in subs or (not all_topics and name not in (topics or ())):
                continue
            if name in SKIP and not topics:
                continue
            if not node.get_publishers_info_by_topic(name):
                continue
            msgtype = types[0]
            writer.flush()                   # a new channel starts a fresh chunk
            writer.add_topic(name, msgtype)
            counts[name] = 0

            def cb(data, name=name, msgtype=msgtype):
                writer.write(name, msgtype, time.time_ns(), data)   # receipt, system clock
                counts[name] += 1
                state["last_msg"] = time.monotonic()
                state["dirty"] = True
            subs[name] = node.create_subscription(msg_class(msgtype), name, cb,
                                                  _qos_for(node, name), raw=True)

    def spin_for(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)

    try:
        writer.write_metadata()
        next_discover = next_flush = next_meta = 0.0
        while not state["stop"]:
            now = time.monotonic()
            if now >= next_discover:
                discover()
                next_discover = now + 0.2
            if now >= next_flush:
                writer.flush()
                next_flush = now + FLUSH_S
            if now >= next_meta and state["dirty"]:
                writer.flush(fsync=True)
                writer.write_metadata()
                state["dirty"] = False
                next_meta = now + METADATA_S
            spin_for(0.01)
        # drain what DDS has delivered: until QUIET_S without a message, at most DRAIN_S
        end = time.monotonic() + DRAIN_S
        while True:
            spin_for(0.05)
            now = time.monotonic()
            if now >= end or now - state["last_msg"] >= QUIET_S:
                break
        node.destroy_node()
        writer.close()
    except UserError as e:
        writer.abort()
        raise UserError(f"{e}; the recording stopped after {sum(counts.values())} messages "
                        f"(what reached the disk: `atb-neck reindex {out}`)") from None
    log("record: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f" -> {out}")
    return counts


def main(a) -> int:
    isolation.loopback_default()
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        record(a.output, a.topics, a.all)
    finally:
        rclpy.try_shutdown()
    return 0
