"""`atb-neck record -o DIR [TOPICS | --all]`: record to rosbag2 MCAP.

Raw subscriptions (CDR bytes written as received, header.stamp kept), message log time =
receipt time. SIGINT flushes and closes the bag, so an interrupted recording is a valid bag
with every message received. Refuses to overwrite. A subscription matches its publishers'
reliability (reliable when they all offer it, else best-effort), so nothing is refused.
"""

from __future__ import annotations

import signal

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy

from .. import bagio
from .conversions import msg_class


def _qos_for(node, topic):
    infos = node.get_publishers_info_by_topic(topic)
    reliable = bool(infos) and all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                                   for i in infos)
    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT)




def record(out, topics=None, all_topics=False, log=print):
    writer = bagio.BagWriter(out)          # refuses an existing path
    node = rclpy.create_node("atb_neck_recorder")
    subs, counts = {}, {}
    stop = {"flag": False}

    def on_sigint(*_):
        stop["flag"] = True
    signal.signal(signal.SIGINT, on_sigint)
    signal.signal(signal.SIGTERM, on_sigint)

    def discover():
        for name, types in node.get_topic_names_and_types():
            if name in subs or (not all_topics and name not in (topics or ())):
                continue
            if name in ("/rosout", "/parameter_events") and not topics:
                continue
            if not node.get_publishers_info_by_topic(name):
                continue
            msgtype = types[0]
            writer.add_topic(name, msgtype)
            counts[name] = 0

            def cb(data, name=name, msgtype=msgtype):
                writer.write(name, msgtype, node.get_clock().now().nanoseconds, data)
                counts[name] += 1
            subs[name] = node.create_subscription(msg_class(msgtype), name, cb,
                                                  _qos_for(node, name), raw=True)
    try:
        last = 0.0
        import time
        while not stop["flag"]:
            now = time.monotonic()
            if now - last > 0.2:
                discover()
                last = now
            rclpy.spin_once(node, timeout_sec=0.02)
        # drain what is already delivered
        for _ in range(50):
            rclpy.spin_once(node, timeout_sec=0.0)
    finally:
        writer.close()
        node.destroy_node()
    log("record: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f" -> {out}")
    return counts


def main(a) -> int:
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        record(a.output, a.topics, a.all)
    finally:
        rclpy.try_shutdown()
    return 0
