"""The ladder shows every channel's error in units of its noise floor (what the fits minimise),
and the combined figure, so the fall is visible at every step."""

import re
from pathlib import Path

import numpy as np

from atb_neck_ros.analysis.identification.ladder import over_floor
from atb_neck_ros.analysis.reporting.report import _plot_ladder
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]


def test_over_floor_is_rms_per_floor_and_their_sample_weighted_combination():
    steps = [{"added": None, "rms": {"head_fz": 2.0, "head_fx": 0.3, "head_disp": 0.01},
              "residual_noise": {"head_fz": 0.2, "head_fx": 0.3}},
             {"added": "seat_coupling", "rms": {"head_fz": 0.25, "head_fx": 0.3}}]
    over_floor(steps)
    assert steps[0]["rms_over_floor"] == {"head_fz": 10.0, "head_fx": 1.0}   # unscored: out
    assert steps[1]["rms_over_floor"] == {"head_fz": 1.25, "head_fx": 1.0}   # last floor kept
    assert np.isclose(steps[0]["combined_over_floor"], np.sqrt((100 + 1) / 2))
    assert _plot_ladder(steps).startswith("<img src='data:image/png;base64,")


def test_ladder_command_prints_each_channel_against_its_floor(tmp_path):
    """`atb-neck ladder` on a record with one hidden effect: two steps, every scored channel
    shown in floors at each, the combined figure falling to the floor. 1.3: the completeness
    bound on the variance ratio at these sizes (F quantile, 320 vs ~70 samples) is ≈ 1.8,
    i.e. ≈ 1.3 in RMS."""
    out = tmp_path / "fitted.yaml"
    p = cli("ladder", ROOT / "test/data/hidden/hidden_seat", "--config",
            ROOT / "config/l7_slip.yaml", "--drive", "/seat/imu", "--write-config", out)
    assert p.returncode == 0, p.stderr[-2000:]
    steps = [ln for ln in p.stdout.splitlines() if ln.startswith("step ")]
    assert len(steps) == 2 and "seat_coupling" in steps[1], p.stdout
    combined = []
    for ln in steps:
        per = dict(re.findall(r"(head_\w+) ([\d.]+)", ln))
        assert set(per) == {"head_fz", "head_fx", "head_rate"}, ln
        combined.append(float(re.search(r"all ([\d.]+)", ln).group(1)))
    assert combined[1] < 0.2 * combined[0]
    assert all(float(v) <= 1.3 for v in re.findall(r"head_\w+ ([\d.]+)", steps[1])), steps[1]
    assert out.exists()
