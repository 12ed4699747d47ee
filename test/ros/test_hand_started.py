"""The README's "record by hand" section run as written (bash, real processes, real DDS on an
isolated loopback domain): recorder, node and player started by hand keep 895 of 895 on every
drive, measured and predicted topic, the recorder says so per topic and exits 0, the recording
passes a strict reader, and ``compare`` of it uses the source bag's test time zero and
provenance: the same head-z RMS as ``compare BAG --config`` to 1e-9. Then a replay recording
keeps the source's and the replay's metadata and compares the same way.
(bags/l7_drop_10g is a reconstruction from published peaks; not the original recording.)"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from test.ros.harness import ROOT  # sets the isolated domain first

pytest.importorskip("rclpy")
from atb_neck_ros import bagio  # noqa: E402
from atb_neck_ros.messages import PREDICTED_TOPICS  # noqa: E402
from atb_neck_ros.ros.replay import expected_counts  # noqa: E402
from test.bagio import strict  # noqa: E402
from test import atb, docs  # noqa: E402

TITLE = "Record by hand: recorder, node and player started as a ROS user starts them"
BAG, CFG = ROOT / "bags" / "l7_drop_10g", ROOT / "config" / "l7_slip.yaml"


def _block():
    body = docs.section(TITLE)
    lines = body.split("\n\n", 2)[1].splitlines()
    assert all(ln.startswith("    ") for ln in lines), lines
    return "\n".join(ln[4:] for ln in lines)


def _env():
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    return env


def _cli(*args):
    p = atb.cli(*args)          # the analysis of the recording: in this process
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout


def _same_rms(rec, drive):
    got = json.loads(_cli("compare", rec, "--json"))["passes"]
    ref = json.loads(_cli("compare", BAG, "--config", CFG, "--drive", drive, "--json"))
    assert len(got) == 1 and got[0]["time_reference"] == ref["time_reference"] == "impact"
    a, b = (c["channels"]["head_fz"]["rms"] for c in (got[0]["compare"], ref))
    assert abs(a - b) <= 1e-9 * abs(b), (a, b)
    return got[0]


@pytest.mark.readme("atb-neck record", "atb-neck run", "atb-neck play", "atb-neck compare")
def test_record_by_hand_as_written(tmp_path):
    script = _block().replace("out/", f"{tmp_path}/")
    p = subprocess.run(["bash", "-c", script], cwd=ROOT, env=_env(), capture_output=True,
                       text=True, timeout=300)
    out = p.stdout + p.stderr
    assert "record exit 0" in out, out[-3000:]
    rec = tmp_path / "by_hand"
    want = expected_counts(BAG, "/seat/imu")
    bag = bagio.read_bag(rec, recorded_order=True)
    got = {t: len(bag.series[t]) for t in want if t in bag.series}
    assert got == want, out[-3000:]                       # 895 of 895, 448 of 448
    for t in ("/seat/imu", *PREDICTED_TOPICS):
        assert f"record: {t}: 895 messages, 0 gaps" in out, out[-3000:]
    assert "INCOMPLETE" not in out and "note: this recording is of a bag reconstructed" in out
    strict.assert_strict(rec)
    assert bag.custom["source.test_time_zero_ns"] == "295000000"
    _same_rms(rec, "/seat/imu")


def test_replay_recording_keeps_its_source(tmp_path):
    from atb_neck_ros.ros.replay import replay
    r = replay(BAG, CFG, tmp_path / "rep", log=lambda *_: None)
    assert r.exit_code == 0, (r.missing, r.problems)
    custom = bagio.read_bag(tmp_path / "rep", topics=[]).custom
    assert custom["source.provenance"] == bagio.RECONSTRUCTION_NOTE
    assert custom["replay.config"] == str(CFG) and custom["replay.start_time"]
    assert json.loads(custom["replay.node_parameters"])["drive_topic"] == "/chest/imu"
    strict.assert_strict(tmp_path / "rep")
    p = _same_rms(tmp_path / "rep", "/chest/imu")
    assert p["complete"] and not p["incomplete"]
