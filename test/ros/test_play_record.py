"""atb-neck play / record as processes on an isolated domain: remap, rate, start offset,
clock; an interrupted recording is a valid bag with every message; no overwrite."""

import time

import numpy as np
import pytest

from test.ros.harness import ROOT, Procs  # sets the isolated domain first

pytest.importorskip("rclpy")
from atb_neck_ros import bagio  # noqa: E402

BAG = ROOT / "bags" / "l7_drop_10g"


@pytest.mark.readme("atb-neck play")
@pytest.mark.readme("atb-neck record")
def test_play_options_into_recorder(tmp_path):
    procs = Procs()
    out = tmp_path / "rec"
    try:
        rec = procs.start("-m", "atb_neck_ros.cli", "record", "-o", out, "/renamed/seat",
                          "/clock")
        time.sleep(1.0)
        play = procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--topics", "/seat/imu",
                           "--remap", "/seat/imu:=/renamed/seat", "--rate", "2.0",
                           "--start-offset", "0.4", "--clock", "--delay", "1.0")
        t0 = time.monotonic()
        text, _ = play.communicate(timeout=60)
        wall = time.monotonic() - t0
        assert play.returncode == 0, text
        assert "lateness median" in text
        time.sleep(1.0)
        assert procs.sigint(rec, 5.0) == 0, procs.tail(rec)
    finally:
        procs.stop_all()
    src = bagio.read_bag(BAG).get("/seat/imu")
    expected = int(np.sum(src.t >= src.t[0] + 0.4 - 1e-9))
    got = bagio.read_bag(out)
    assert len(got.get("/renamed/seat")) == expected            # every message, none lost
    assert np.allclose(got.get("/renamed/seat").t, src.t[src.t >= src.t[0] + 0.4 - 1e-9])
    assert "/clock" in got.topics
    span = (src.t[-1] - src.t[0] - 0.4) / 2.0                    # rate 2: half the time
    # it ends: delay + playback + start-up, the wait for the recorder to subscribe and for it
    # to acknowledge every message (the 0.25 s of playback is too short to time the rate here)
    assert wall < 1.0 + span + 10.0


def test_record_refuses_to_overwrite(tmp_path):
    procs = Procs()
    out = tmp_path / "exists"
    out.mkdir()
    try:
        p = procs.start("-m", "atb_neck_ros.cli", "record", "-o", out, "--all")
        text, _ = p.communicate(timeout=30)
    finally:
        procs.stop_all()
    assert p.returncode == 2 and "refusing to overwrite" in text
