"""The L7 ladder: from l7_slip driven by /seat/imu, diagnose → add until the verdict is none.
It must find the effects the reconstruction hid, lower the error at every step, end within
1.5× the bag's head-z noise, and equal the shipped config/l7_fitted.yaml."""

from dataclasses import replace
from pathlib import Path

import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.identification.ladder import ladder
from atb_neck_ros.analysis.evaluation.runs import run
from test import atb

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "l7_drop_10g"
def _hidden_by_reconstruction():
    """The truth, read only for the assertion: the reconstruction's effects beyond l7_slip."""
    from atb_neck_ros.synth import l7
    return set(l7.truth_spec(l7.CALIBRATED).effects) - set(l7.SLIP_III)


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    """The ladder, once a session for every worker (`test.atb.once`)."""
    return atb.once(tmp_path_factory, "l7_ladder", _l7_ladder)


def _l7_ladder(_):
    cfg = replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
    return ladder(run(cfg, BAG))


def test_ladder_discovers_the_hidden_effects(steps):
    added = {s["added"] for s in steps[1:]}
    assert added == _hidden_by_reconstruction(), [s["added"] for s in steps]
    assert "stop" in steps[-1] and "none" in steps[-1]["stop"]


def test_error_falls_at_every_step_to_the_noise(steps):
    total = [s["total_rms_over_noise"] for s in steps]
    assert all(b < a for a, b in zip(total, total[1:])), total
    z = [s["rms"]["head_fz"] for s in steps]
    assert z[-1] < 0.1 * z[0]
    assert z[-1] <= 1.5 * steps[0]["noise"]["head_fz"], (z[-1], steps[0]["noise"])


def test_shipped_fitted_config_is_the_ladder_result(steps):
    shipped = config.load(ROOT / "config" / "l7_fitted.yaml").spec.effects
    final = steps[-1]["config"].spec.effects
    assert set(shipped) == set(final)
    for name, params in final.items():
        for k, v in params.items():
            assert shipped[name][k] == pytest.approx(v, rel=0.05, abs=1e-6), (name, k)
