"""`atb-neck compare` and `atb-neck ladder` as the README writes them, on hidden_none: the bag
is l7_slip exactly (seat drive) plus sensor noise, so the residual is the noise and the ladder
adds nothing."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros import bagio, config
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "test" / "data" / "hidden" / "hidden_none"
CFG = ROOT / "config" / "l7_slip.yaml"


def _noise_sigma(values, t, t0):
    """White sensor noise σ from the pre-impact record (successive differences: no trend)."""
    pre = values[t < t0 - 0.02]
    return float(np.std(np.diff(pre)) / math.sqrt(2))


@pytest.mark.readme("atb-neck compare")
def test_compare_residual_is_the_sensor_noise():
    p = _cli("compare", BAG, "--config", CFG, "--drive", "/seat/imu", "--json", "--cfc", "0")
    assert p.returncode == 0, p.stderr[-2000:]
    c = json.loads(p.stdout)
    head = bagio.read_bag(BAG).get("/head/imu")
    t0 = bagio.read_bag(BAG).t_zero
    for name, values in (("head_fz", head.values["lin"][:, 2]),
                         ("head_rate", head.values["ang"][:, 1])):
        sigma = _noise_sigma(values, head.t, t0)
        # the model is the truth: only noise is left. ≥ 0.8 σ (estimation error of σ and of
        # the RMS, ~4 % each over ~300 samples), ≤ 1.5 σ (drive noise through the model; the
        # diagnosis's completeness bound)
        assert 0.8 * sigma <= c["channels"][name]["rms"] <= 1.5 * sigma, (name, sigma)
    assert c["provenance"] and c["filter"]["sae_j211_cfc"] in (None, 0)


@pytest.mark.readme("atb-neck ladder")
def test_ladder_adds_nothing_to_the_true_model(tmp_path):
    out = tmp_path / "ladder.yaml"
    p = _cli("ladder", BAG, "--config", CFG, "--drive", "/seat/imu", "--write-config", out)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "step 0: baseline" in p.stdout and "step 1" not in p.stdout
    assert "verdict none" in p.stdout
    assert set(config.load(out).spec.effects) == set(config.load(CFG).spec.effects)
