"""Post-analysis of recordings from their own predicted topics (analysis/recordings/recording.py):
pass boundaries on synthetic stamps; on a recording of one simulated pass, the no-config
compare equals the --config one (same channels, window, filter) to 1e-9; the README's
commands of that section as written."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.recordings.recording import boundaries
from atb_neck_ros.analysis.evaluation.runs import run
from test import docs  # noqa: E402
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]
CLI = [sys.executable, "-m", "atb_neck_ros.cli"]


def readme_commands(title):
    """The `atb-neck ...` lines of a README section, comments stripped, as written."""
    return [c for c in docs.section_commands(title) if c.startswith("atb-neck ")]


def test_boundaries_at_loops_gaps_and_the_logged_change():
    one = np.round(np.arange(0.0, 1.0, 1e-3), 6)
    t = np.concatenate([one, one, one])
    t = np.delete(t, np.arange(2300, 2400))          # 100 ms gap in loop 3 (a node reset)
    log = np.arange(len(t)) * 1_000_000
    since = one[500]                                  # change took effect at 0.5 s of loop 2
    at_rest = np.zeros(len(t), bool)
    at_rest[[0, 1000, 1500, 2000, 2300]] = True       # where the model (re)started
    want = [(0, "start", None), (1000, "bag", None), (1500, "parameters", 1),
            (2000, "bag", None), (2300, "drive", None)]
    # the status arrives 150 ms later; or, with the recorder's predicted backlog, 0.8 s
    # earlier than the sample is logged (log times are receipt times per topic)
    for lag in (150_000_000, -800_000_000):
        changes = [(1, log[1500] + lag, since, "effects.x.enabled=True")]
        got = [(i, why.split()[0], c) for i, why, c, _ in
               boundaries(t, log, changes, at_rest=at_rest)]
        assert got == want, lag


def _flat(d, pre=""):
    if isinstance(d, dict):
        return {k: v for key, val in d.items() for k, v in _flat(val, f"{pre}.{key}").items()}
    if isinstance(d, list):
        return {k: v for i, val in enumerate(d) for k, v in _flat(val, f"{pre}[{i}]").items()}
    return {pre: d}


def test_simulated_recording_equals_the_config_result(tmp_path):
    cmds = readme_commands("Post-analysis of recordings")
    assert [c.split()[:3] for c in cmds] == [["atb-neck", "simulate", "bags/l7_drop_10g"],
                                             ["atb-neck", "compare", "out/l7_sim"],
                                             ["atb-neck", "compare", "out/l7_sim"]]
    for c in cmds:                                   # as written, out/ in a temporary place
        args = shlex.split(c.replace("out/", f"{tmp_path}/"))[1:]
        p = subprocess.run(CLI + args, cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, (c, p.stderr[-2000:])
        if c == "atb-neck compare out/l7_sim":
            assert "pass by pass" in p.stdout and "reconstructed from published peak" in p.stdout
    rec = tmp_path / "l7_sim"
    p = cli("compare", rec, "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    passes = json.loads(p.stdout)["passes"]
    assert len(passes) == 1 and passes[0]["complete"]
    got = passes[0]["compare"]
    want = compare(run(config.load(ROOT / "config" / "l7_fitted.yaml"), rec))
    common = sorted(set(got["channels"]) & set(want["channels"]))
    assert common == ["head_fx", "head_fz", "head_rate"]
    a = _flat({k: got["channels"][k] for k in common})
    b = _flat({k: want["channels"][k] for k in common})
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float):
            assert abs(a[k] - b[k]) <= 1e-9 * max(1.0, abs(b[k])), k
        else:
            assert a[k] == b[k], k
    assert got["failure_windows"] == [w for w in want["failure_windows"]
                                      if w["channel"] in common]
    assert got["window_ms"] == want["window_ms"] and got["filter"] == want["filter"]


def test_no_config_and_no_predictions_is_one_line():
    p = cli("compare", "bags/l7_drop_10g")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "no --config" in lines[0] and "predicted" in lines[0]


def test_a_pass_with_missing_predictions_says_where():
    """The issue's hand-started recording: the first prediction and four at 67-70 ms missing
    against the recorded drive (node up before it); a drive sample from before the node was
    up is not expected of it."""
    from atb_neck_ros import bagio
    from atb_neck_ros.analysis.recordings.recording import STARTED, prediction_gaps
    t = np.round(np.arange(0.0, 0.895, 1e-3), 6)
    log = 10 ** 18 + np.arange(len(t)) * 1_000_000
    drive = bagio.Series("/seat/imu", "sensor_msgs/msg/Imu", t, {}, log_ns=log)
    pred = np.delete(t, [0, 67, 68, 69, 70])
    g = prediction_gaps(drive, pred, int(log[400]), STARTED, node_up_ns=int(log[0]) - 1)
    assert (g.missing, g.gaps) == (5, 2) and abs(g.at_s - 0.067) < 1e-9
    late = prediction_gaps(drive, pred, int(log[400]), STARTED, node_up_ns=int(log[1]))
    assert late.missing == 4                       # sample 0 came before the node was up
