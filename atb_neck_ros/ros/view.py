"""`atb-neck view --live`: the ROS side of the Foxglove bridge (no physics here).

Discovers the graph's topics (every 0.2 s, like the recorder), subscribes raw (CDR bytes as
received, QoS matched to the publishers) and logs each message on a Foxglove channel of the
same name, log time = receipt time. The server itself is :mod:`atb_neck_ros.viewer`.
"""

from __future__ import annotations

import signal
import time

import rclpy

from .conversions import msg_class
from .recorder import _qos_for

SKIP = ("/rosout", "/parameter_events")


def bridge(log=print) -> dict:
    """Forward live topics to Foxglove channels until SIGINT/SIGTERM; returns message counts."""
    from .. import viewer
    node = rclpy.create_node("atb_neck_view")
    channels, subs, counts = {}, {}, {}
    stop = {"flag": False}

    def on_signal(*_):
        stop["flag"] = True
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    def discover():
        for name, types in node.get_topic_names_and_types():
            if name in subs or name in SKIP or not node.get_publishers_info_by_topic(name):
                continue
            try:
                channels[name] = viewer.channel(name, types[0])
            except Exception:  # noqa: BLE001 - a type rosbags does not know: not shown
                continue
            counts[name] = 0

            def cb(data, name=name):
                channels[name].log(bytes(data), log_time=time.time_ns())
                counts[name] += 1
            subs[name] = node.create_subscription(msg_class(types[0]), name, cb,
                                                  _qos_for(node, name), raw=True)
            log(f"view: forwarding {name} ({types[0]})")
    try:
        last = 0.0
        while not stop["flag"]:
            if time.monotonic() - last > 0.2:
                discover()
                last = time.monotonic()
            rclpy.spin_once(node, timeout_sec=0.02)
    finally:
        node.destroy_node()
        for ch in channels.values():
            ch.close()
    return counts


def main(port: int, host: str, log=print) -> int:
    from .. import viewer
    server = viewer.start_server(port, host)
    log(f"serving the live ROS graph (domain {__import__('os').environ.get('ROS_DOMAIN_ID', '0')})"
        f" at ws://{host}:{server.port}")
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        counts = bridge(log=log)
    finally:
        server.stop()
        rclpy.try_shutdown()
    log("view: " + (", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "no messages"))
    return 0
