"""replay's drain gives up on a recording that stops growing, even while /diagnostics (which
the node publishes every 0.2 s whatever happens) keeps its metadata changing."""

import threading
import time

import yaml

from atb_neck_ros.ros import replay


def _metadata(out, counts):
    info = {"rosbag2_bagfile_information": {"topics_with_message_count": [
        {"topic_metadata": {"name": t}, "message_count": n} for t, n in counts.items()]}}
    (out / "metadata.yaml").write_text(yaml.safe_dump(info))


def test_drain_stalls_on_the_expected_topics_not_on_diagnostics(tmp_path, monkeypatch):
    monkeypatch.setattr(replay, "STALL_TIMEOUT", 1.0)
    expected = {"/chest/imu": 10, "/predicted/head/imu": 10}
    stop = threading.Event()

    def diagnostics_tick():
        k = 0
        while not stop.is_set():
            k += 1
            _metadata(tmp_path, {"/chest/imu": 10, "/predicted/head/imu": 7, "/diagnostics": k})
            time.sleep(0.1)
    _metadata(tmp_path, {"/chest/imu": 10, "/predicted/head/imu": 7, "/diagnostics": 0})
    th = threading.Thread(target=diagnostics_tick, daemon=True)
    th.start()
    try:
        t0 = time.monotonic()
        problems = replay._drain(tmp_path, expected, {}, tmp_path, lambda *_: None)
        took = time.monotonic() - t0
    finally:
        stop.set()
        th.join()
    assert took < 10, took                     # was DRAIN_TIMEOUT (600 s) before
    assert len(problems) == 1 and "still missing /predicted/head/imu 3" in problems[0]
