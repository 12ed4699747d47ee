"""`atb-neck record -o DIR [TOPICS | --all]`: record to rosbag2 MCAP, crash-safe.

Raw subscriptions (CDR bytes written as received, header.stamp kept), message log time =
receipt time. A subscription matches its publishers' reliability (reliable when they all offer
it, else best-effort), so nothing is refused; a reliable one keeps every sample (KEEP_ALL)
however far behind the recorder falls. Refuses to overwrite.

Crash safety: every ``FLUSH_S`` the open MCAP chunk goes to disk as a whole chunk
(and before each new topic), and metadata.yaml is written at start and refreshed every
``METADATA_S`` (fsync'ed then), so a recorder killed without warning loses at most the last
0.5 s, and ``atb-neck reindex DIR`` (or any reader, with a warning) recovers the rest. SIGINT or
SIGTERM drains what DDS has already delivered (until ``QUIET_S`` pass without a message, at
most ``DRAIN_S``), then closes the bag. A disk error is one line naming what to do, exit 2.

Loud where not lossless: at stop, per topic, the messages and the gaps in their stamps; a
predicted topic is checked against the drive stamps it answers (the node's ``drive_topic``
from /diagnostics): a drive sample recorded while the node ran without its prediction is a
gap, and the recorder exits 3 (analysis/recordings/stamp_gaps.py).

``--source BAG``: the bag being played, whose ``custom_data`` (provenance, test time zero) the
recording keeps under ``source.<key>`` (analysis of the recording then refers to it).
"""

from __future__ import annotations

import signal
import time
from array import array

import rclpy
from rclpy.executors import SingleThreadedExecutor

from .. import bagio
from ..analysis.recordings import stamp_gaps as gapsmod
from ..errors import UserError
from ..messages import PREDICTED_TOPICS
from . import data_path, isolation, qos
from .conversions import msg_class
from .drive_handover import stamp_ns

FLUSH_S = 0.25
METADATA_S = 0.5
QUIET_S, DRAIN_S = 0.3, 3.0
SKIP = ("/rosout", "/parameter_events")
STAMPED = {"sensor_msgs/msg/Imu", "sensor_msgs/msg/JointState", "geometry_msgs/msg/PointStamped",
           "geometry_msgs/msg/WrenchStamped"}
EXIT_GAPS = 3


def source_custom(source) -> dict:
    """custom_data for a recording of the bag ``source``: its own keys under ``source.``."""
    if source is None:
        return {}
    bag = bagio.read_bag(source, topics=[])
    return {"source.bag": str(source),
            **{f"source.{k}": v for k, v in bag.custom.items() if v not in (None, "")}}


def record(out, topics=None, all_topics=False, log=print, source=None, custom=None):
    """Record until SIGINT/SIGTERM; returns {topic: Gaps} (messages and gaps per topic)."""
    extra = {**source_custom(source), **(custom or {})}
    state = {"stop": False, "last_msg": time.monotonic(), "dirty": False, "last_log": 0}

    def on_signal(*_):
        state["stop"] = True
    # before the node is on the graph: whoever sees it may stop it at once (a SIGINT in
    # between was a KeyboardInterrupt, exit 130 and a bag not closed)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    writer = bagio.BagWriter(out, extra, atomic=False)     # refuses an existing path
    node = rclpy.create_node("atb_neck_recorder")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    subs, counts, stamps, logs, last_diag = {}, {}, {}, {}, []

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
            stamped = msgtype in STAMPED or name == "/diagnostics"
            if stamped:              # 8 bytes a message (a 10-minute 1 kHz session: ~50 MB)
                stamps[name], logs[name] = array("q"), array("q")

            def cb(data, name=name, msgtype=msgtype, stamped=stamped):
                # receipt, system clock; never before the previous message (a clock stepped
                # back would put messages out of log-time order on disk)
                now = state["last_log"] = max(time.time_ns(), state["last_log"])
                writer.write(name, msgtype, now, data)
                counts[name] += 1
                if stamped:
                    stamps[name].append(stamp_ns(data) or 0)
                    logs[name].append(now)
                    if name == "/diagnostics":
                        last_diag[:] = [bytes(data)]
                state["last_msg"] = time.monotonic()
                state["dirty"] = True
            profile = qos.matching(node.get_publishers_info_by_topic(name), none=False)
            subs[name] = node.create_subscription(msg_class(msgtype), name, cb, profile,
                                                  raw=True)

    def spin_for(seconds):
        # every message already queued per wake (the node's data path), not one callback
        # per executor turn: at ~7000 messages/s (--all at 1 kHz) the executor's per-wake
        # cost left the recorder minutes behind the node on a loaded machine
        end = time.monotonic() + seconds
        data_path.spin(executor, lambda: tuple(subs.values()),
                       stop=lambda: time.monotonic() >= end)

    try:
        _loop(state, writer, discover, spin_for)
        node.destroy_node()
        writer.close()
    except UserError as e:
        writer.abort()
        raise UserError(f"{e}; the recording stopped after {sum(counts.values())} messages "
                        f"(what reached the disk: `atb-neck reindex {out}`)") from None
    predicted = [t for t in PREDICTED_TOPICS if all_topics or t in (topics or ())]
    report = stop_report(stamps, logs, last_diag[0] if last_diag else None, predicted)
    for name in sorted(set(counts) | {n for n in report if n in PREDICTED_TOPICS}):
        g = report.get(name)
        log(f"record: {name}: " + (g.describe() if g else f"{counts[name]} messages"))
    for line in gapsmod.missing_lines(report, "record", predicted):
        log(line)
    log(f"record: {sum(counts.values())} messages -> {out}")
    return report


def _loop(state, writer, discover, spin_for) -> None:
    """Record until ``state["stop"]``: discover new topics every 0.2 s, flush the open chunk
    every ``FLUSH_S``, refresh metadata.yaml every ``METADATA_S`` (fsync'ed); then drain what
    DDS has delivered, until ``QUIET_S`` without a message, at most ``DRAIN_S``."""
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
    end = time.monotonic() + DRAIN_S
    while True:
        spin_for(0.05)
        now = time.monotonic()
        if now >= end or now - state["last_msg"] >= QUIET_S:
            break


def _drive_topic(data, logs):
    """(The node's drive topic from the last recorded /diagnostics, the first one's log ns)."""
    if data is None:
        return None, None
    msg = bagio.TYPESTORE.deserialize_cdr(data, "diagnostic_msgs/msg/DiagnosticArray")
    for st in msg.status:
        for kv in st.values:
            if kv.key == "drive_topic":
                return kv.value, logs["/diagnostics"][0]
    return None, None


def stop_report(stamps, logs, last_diagnostics, predicted=tuple(PREDICTED_TOPICS)) -> dict:
    """{topic: Gaps} of what was recorded (analysis.recordings.stamp_gaps.of_recording), the drive
    topic from the last recorded /diagnostics."""
    drive, node_up = _drive_topic(last_diagnostics, logs)
    return gapsmod.of_recording(stamps, logs, drive, node_up, predicted)


def main(a) -> int:
    isolation.loopback_default()
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        meta = dict(m.partition("=")[::2] for m in getattr(a, "meta", None) or ())
        report = record(a.output, a.topics, a.all, source=getattr(a, "source", None),
                        custom=meta)
    finally:
        rclpy.try_shutdown()
    short = any(g.missing for n, g in report.items() if n in PREDICTED_TOPICS)
    return EXIT_GAPS if short else 0
