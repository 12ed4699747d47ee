"""`atb-neck view`: the Foxglove WebSocket server, checked with a real WebSocket client
speaking the Foxglove protocol (JSON advertise/subscribe; binary messageData frames = opcode 1,
u32 subscription id, u64 log time ns, CDR payload; client playback control = opcode 3). The
client offers both subprotocols; foxglove-sdk 0.30 accepts only foxglove.sdk.v1."""

import json
import queue
import struct
import sys
import threading
import time

import numpy as np
import pytest

from test.ros.harness import ROOT, Procs  # sets the isolated domain first

from atb_neck_ros import bagio, config
from atb_neck_ros.bagio import TYPESTORE
from atb_neck_ros.messages import BODY_TOPIC, BODY_TYPE, PREDICTED_TOPICS

from test.atb import cli
from test.bagio.test_foxglove_readable import flatten

# s for `atb-neck view` to exit after SIGINT: it stops its playback thread (≤ 2 s) and the
# websocket server; at load 6–12 that took over 5 s twice in mixed runs (it is 0.1 s alone)
VIEW_STOP_S = 20.0

websockets = pytest.importorskip("websockets")
BAG = ROOT / "bags" / "l7_drop_10g"
CFG = ROOT / "config" / "l7_slip.yaml"


class FoxgloveClient:
    def __init__(self, port):
        from websockets.sync.client import connect
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"],
                          max_size=None, max_queue=None)
        self.channels, self.server_info, self.states = {}, None, []
        self.subs = {}

    def read_control(self, until, timeout=15.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not until():
            try:
                m = self.ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            self._handle(m, [])
        return until()

    def _handle(self, m, sink):
        if isinstance(m, str):
            d = json.loads(m)
            if d["op"] == "serverInfo":
                self.server_info = d
            elif d["op"] == "advertise":
                self.channels.update({c["id"]: c for c in d["channels"]})
        elif m[0] == 1:
            sub, ns = struct.unpack_from("<IQ", m, 1)
            sink.append((self.subs[sub]["topic"], ns, bytes(m[13:])))
        elif m[0] == 5:
            self.states.append(m[1])           # playback state: 0 playing … 3 ended

    def subscribe(self, topics=None):
        chans = [c for c in self.channels.values() if topics is None or c["topic"] in topics]
        base = len(self.subs)
        for k, c in enumerate(chans):
            self.subs[base + k] = c
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": base + k, "channelId": c["id"]} for k, c in enumerate(chans)]}))

    def collect(self, until, timeout):
        out, end = [], time.monotonic() + timeout
        while time.monotonic() < end and not until(out):
            try:
                m = self.ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            self._handle(m, out)
        return out

    def playback(self, play=True, speed=1.0, seek_ns=None, request_id="r1"):
        rid = request_id.encode()
        self.ws.send(struct.pack("<BBfBQI", 3, 0 if play else 1, speed, seek_ns is not None,
                                 seek_ns or 0, len(rid)) + rid)

    def decode(self, topic, payload):
        schema = next(c["schemaName"] for c in self.channels.values() if c["topic"] == topic)
        return TYPESTORE.deserialize_cdr(payload, schema)


def _port(proc, timeout=30.0):
    """The ws:// port from the server's first output line (read on a thread: no hang)."""
    q = queue.Queue()
    threading.Thread(target=lambda: q.put(proc.stdout.readline()), daemon=True).start()
    try:
        line = q.get(timeout=timeout)
    except queue.Empty:
        pytest.fail("view printed nothing")
    assert "ws://127.0.0.1:" in line, line
    return int(line.rsplit(":", 1)[1].split()[0])


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "sim"
    p = cli("simulate", ROOT / "test" / "data" / "hidden" / "hidden_none", "--config", CFG,
            "--drive", "/seat/imu", "-o", out)
    assert p.returncode == 0, p.stderr
    return out


def _bag_messages(path):
    from rosbags.rosbag2 import Reader
    out = {}
    with Reader(path) as r:
        for conn, ns, data in r.messages():
            out[conn.topic, ns] = TYPESTORE.deserialize_cdr(data, conn.msgtype)
    return out


@pytest.mark.readme("atb-neck view")
def test_view_streams_a_bag_with_play_controls(sim):
    procs = Procs()
    try:
        view = procs.start("-m", "atb_neck_ros.cli", "view", sim, "--port", "0", "--speed", "4")
        client = FoxgloveClient(_port(view))
        expected = _bag_messages(sim)
        topics = {t for t, _ in expected}
        assert client.read_control(lambda: {c["topic"] for c in client.channels.values()}
                                   >= topics)
        assert "playbackControl" in client.server_info["capabilities"]
        assert set(PREDICTED_TOPICS) <= {c["topic"] for c in client.channels.values()}
        assert {(c["topic"], c["schemaName"]) for c in client.channels.values()} >= {
            (BODY_TOPIC, BODY_TYPE)}                      # the 3D panel's moving figure
        assert all(c["encoding"] == "cdr" and c["schemaEncoding"] == "ros2msg"
                   for c in client.channels.values())
        client.subscribe()
        got = client.collect(lambda out: len(out) >= len(expected), 60)
        assert len(got) == len(expected)
        for topic, ns, payload in got:            # every message decodes to the bag's values
            assert flatten(client.decode(topic, payload)) == flatten(expected[topic, ns])
        assert client.read_control(lambda: 3 in client.states, 10)       # ended
        # play controls: seek to the middle and play again -> from there on, in order
        times = sorted({ns for _, ns in expected})
        mid = times[len(times) // 2]
        client.playback(True, 4.0, seek_ns=mid)
        again = client.collect(lambda out: len(out) >= 50, 20)
        assert len(again) >= 50 and min(ns for _, ns, _ in again) >= mid
        assert [ns for _, ns, _ in again] == sorted(ns for _, ns, _ in again)
        client.ws.close()
        assert procs.sigint(view, VIEW_STOP_S) == 0, procs.tail(view)
    finally:
        procs.stop_all()


def _wait_subscribed(topic, timeout=20.0):
    """Until some process (the bridge) has a DDS subscription on ``topic``: a volatile topic
    published before that match is lost, and the test would race it."""
    import rclpy
    rclpy.init()
    try:
        node = rclpy.create_node("atb_neck_view_test")
        end = time.monotonic() + timeout
        while time.monotonic() < end and node.count_subscribers(topic) < 1:
            rclpy.spin_once(node, timeout_sec=0.1)
        ok = node.count_subscribers(topic) >= 1
        node.destroy_node()
        return ok
    finally:
        rclpy.try_shutdown()


def test_view_live_forwards_the_running_node():
    """Node + `view --live` + a player: the app's view of the predicted topics carries the
    node's numbers, which equal the model run offline over the same bag."""
    procs = Procs()
    try:
        node = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", CFG)
        view = procs.start("-m", "atb_neck_ros.cli", "view", "--live", "--port", "0")
        client = FoxgloveClient(_port(view))
        want = {"/predicted/head/imu", "/diagnostics"}
        assert client.read_control(lambda: want <= {c["topic"] for c in
                                                    client.channels.values()}, 30)
        client.subscribe(sorted(want))
        # foxglove-sdk 0.30 answered a subscribe sent right after a channel's advertisement
        # with "attempted to subscribe to unknown channel" (1 run in ~10 here): as an app
        # would, subscribe that channel again once
        if not _wait_subscribed("/predicted/head/imu", 5.0):
            client.subscribe(["/predicted/head/imu"])
        if not _wait_subscribed("/predicted/head/imu"):
            procs.stop_all()                 # what the bridge and the node said, then fail
            pytest.fail("the bridge did not subscribe /predicted/head/imu within 20 s\n"
                        f"view (exit {view.poll()}):\n{procs.tail(view, 40)}\n"
                        f"node (exit {node.poll()}):\n{procs.tail(node, 20)}")
        from atb_neck_ros.analysis.evaluation.runs import run
        drive = bagio.read_bag(BAG).get("/chest/imu")
        expected = run(config.load(CFG), BAG).result
        # a quarter of real time: node, bridge, player and this test share 2 loaded cores, and
        # a player that exits while the node still lags loses its last reliable samples
        procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--topics", "/chest/imu",
                    "--delay", "0.5", "--rate", "0.25")
        got = client.collect(lambda out: sum(t == "/predicted/head/imu" for t, _, _ in out)
                             >= len(drive), 60)
        by_stamp = dict(zip(np.round(drive.t * 1e9).astype(int).tolist(),
                            expected.head_fz.tolist()))
        pred = [client.decode(t, p) for t, _, p in got if t == "/predicted/head/imu"]
        assert len(pred) == len(drive)
        for m in pred:                 # the node's own numbers, passed through unchanged
            ns = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
            assert abs(m.linear_acceleration.z - by_stamp[ns]) < 1e-9
        diags = [client.decode(t, p) for t, _, p in got if t == "/diagnostics"]
        assert diags and all(s.name for d in diags for s in d.status)
        client.ws.close()
        assert procs.sigint(view, VIEW_STOP_S) == 0, procs.tail(view)
        assert procs.sigint(node, 3.0) == 0, procs.tail(node)
    finally:
        procs.stop_all()


def test_view_needs_a_bag_or_live_and_names_a_missing_extra(monkeypatch, capsys):
    from atb_neck_ros import foxglove
    from atb_neck_ros.cli import main
    from atb_neck_ros.errors import UserError
    assert main(["view"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "atb-neck: error: view: give a BAG or --live (not both)"
    monkeypatch.setitem(sys.modules, "foxglove", None)
    with pytest.raises(UserError, match=r"pip install 'atb_neck_ros\[foxglove\]'"):
        foxglove.sdk()
