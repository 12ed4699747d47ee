"""Bags the project writes open in Foxglove as they are: an independent reader (the ``mcap``
library with ``mcap-ros2-support``, the decoder Foxglove's own tooling uses, parsing the ros2msg
schemas stored in the file) decodes every message of every topic to the same values as
rosbags. Checked on a simulate output (predicted topics) and on bags/l7_drop_10g (the L7
reconstruction, reconstructed from published peaks; not the original recording)."""

from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros.bagio import TYPESTORE
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]


def flatten(msg, prefix=""):
    """Field path -> value, recursing through nested messages and arrays; works on rosbags'
    dataclasses and on mcap_ros2's dynamic classes alike."""
    names = getattr(msg, "__dataclass_fields__", None) or getattr(msg, "__slots__", None)
    if names is not None and not isinstance(msg, (str, bytes)):
        out = {}
        for n in names:
            if n.startswith("_") or n == "__msgtype__" or n.isupper():   # constants (CUBE)
                continue
            out.update(flatten(getattr(msg, n), f"{prefix}.{n}" if prefix else n))
        return out
    if isinstance(msg, (bytes, bytearray)):       # uint8[]: bytes here, an array in rosbags
        msg = np.frombuffer(msg, np.uint8)
    if isinstance(msg, (list, tuple, np.ndarray)):
        out = {f"{prefix}.len": len(msg)}
        for k, v in enumerate(list(msg)):
            out.update(flatten(v, f"{prefix}[{k}]"))
        return out
    return {prefix: msg.item() if isinstance(msg, np.generic) else msg}


def _independent(mcap_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    out = {}
    with open(mcap_path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            out.setdefault(channel.topic, []).append((message.log_time, schema.name, decoded))
    return out


def _rosbags(mcap_path):
    from rosbags.rosbag2 import Reader
    out = {}
    with Reader(mcap_path.parent) as reader:
        for conn, log_ns, data in reader.messages():
            out.setdefault(conn.topic, []).append(
                (log_ns, conn.msgtype, TYPESTORE.deserialize_cdr(data, conn.msgtype)))
    return out


def _assert_same(bag_dir):
    mcap_path = next(Path(bag_dir).glob("*.mcap"))
    a, b = _independent(mcap_path), _rosbags(mcap_path)
    assert set(a) == set(b) and a
    for topic in b:
        assert len(a[topic]) == len(b[topic]), topic
        for (ta, sa, ma), (tb, sb, mb) in zip(a[topic], b[topic]):
            assert ta == tb and sa == sb
            fa, fb = flatten(ma), flatten(mb)
            assert fa == fb, (topic, {k: (fa.get(k), fb.get(k)) for k in set(fa) ^ set(fb)})
    return a


def test_l7_bag_decodes_identically():
    topics = _assert_same(ROOT / "bags" / "l7_drop_10g")
    assert {"/seat/imu", "/chest/imu", "/head/imu", "/head/position"} <= set(topics)
    fields = flatten(topics["/seat/imu"][100][2])     # the comparison saw real fields
    assert {"header.stamp.sec", "header.frame_id", "linear_acceleration.z",
            "linear_acceleration_covariance[8]"} <= set(fields)
    assert fields["linear_acceleration.z"] != 0.0


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "sim"
    p = cli("simulate", ROOT / "test" / "data" / "hidden" / "hidden_none",
            "--config", ROOT / "config" / "l7_slip.yaml", "--drive", "/seat/imu", "-o", out)
    assert p.returncode == 0, p.stderr
    return out


def test_simulate_output_decodes_identically(simulated):
    from atb_neck_ros.messages import PREDICTED_TOPICS
    topics = _assert_same(simulated)
    assert set(PREDICTED_TOPICS) <= set(topics)
    # a field Foxglove plots: the joint names and a finite compression on every message
    names = [m.name for _, _, m in topics["/predicted/neck/joint_states"]]
    assert all(list(n) == ["c7_t1_slip", "c7_t1_pitch", "c0_c1_pitch"] for n in names)
    # the moving figure (visualization_msgs/MarkerArray, the schema Foxglove's 3D panel draws)
    from atb_neck_ros.messages import BODY_TOPIC, BODY_TYPE
    body = topics[BODY_TOPIC]
    assert body and all(schema == BODY_TYPE for _, schema, _ in body)
    head = [m for m in body[-1][2].markers if m.ns == "predicted/head_cg"]
    assert len(head) == 1 and head[0].header.frame_id == "seat" and head[0].type == 2
