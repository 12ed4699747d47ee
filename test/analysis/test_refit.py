"""Parameters of the starting config the user marks as uncertain (`refit` key, `--refit`):
validated like every key, kept when a config is written, and re-estimated jointly with every
candidate — on a held-out record (`heldout.py`, not our synth path) whose config has its slip
stiffness set 15 % too stiff."""

from dataclasses import replace
from pathlib import Path

import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.identification.diagnosis import diagnose
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.errors import UserError

from . import heldout
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
CFG = ROOT / "config" / "l7_slip.yaml"


def _with_refit(tmp_path, refit):
    text = CFG.read_text().replace("ros__parameters:", f"ros__parameters:\n    refit: {refit}", 1)
    path = tmp_path / "cfg.yaml"
    path.write_text(text)
    return path


def test_refit_key_is_validated_and_kept_when_written(tmp_path):
    cfg = config.load(_with_refit(tmp_path, "[effects.slip_joint.k1, slip_hardening.k2]"))
    assert cfg.refit == ("effects.slip_joint.k1", "effects.slip_hardening.k2")
    config.dump(cfg, tmp_path / "out.yaml")
    assert config.load(tmp_path / "out.yaml").refit == cfg.refit
    for bad, words in (("[effects.nope.k1]", "known effect"),
                       ("[effects.slip_joint.zz]", "not a fitted parameter"),
                       ("[3]", "must be a list")):
        with pytest.raises(UserError) as e:
            config.load(_with_refit(tmp_path, bad))
        assert words in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_refit_of_an_effect_the_config_lacks_is_one_line():
    p = _cli("diagnose", ROOT / "bags" / "l7_drop_10g", "--config", CFG, "--drive", "/seat/imu",
             "--refit", "effects.head_pitch.S1")
    assert p.returncode == 2, p.stderr[-2000:]
    assert "Traceback" not in p.stderr and "head_pitch is not enabled" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_an_uncertain_config_value_is_re_estimated_with_the_candidate(tmp_path):
    """Hidden head pitch; the config's k1 15 % off. Taken as known, the wrong k1 leaves a
    residual the head pitch cannot complete; marked uncertain, it is refitted with the
    candidate: head_pitch `high`, k1 back within 2σ of the truth, and the move said."""
    path = tmp_path / "head"
    truth = heldout.make_bag(path, "head_pitch", {"S1": 150.0, "V1": 1.5}, (7.0, 0.030, 1.5),
                             0.5 * heldout.HEAD_SIGMA, seed=31)
    cfg = replace(config.load(CFG), drive_topic="/seat/imu")
    k1 = heldout.SLIP["k1"]
    cfg = cfg.with_spec(cfg.spec.with_effect(
        "slip_joint", dict(cfg.spec.effects["slip_joint"], k1=1.15 * k1)))
    d = diagnose(run(replace(cfg, refit=("effects.slip_joint.k1",)), path),
                 progress=lambda m: None)
    v, c = d["verdict"], d["candidates"][0]
    assert (v["missing_effect"], v["confidence"]) == (truth["effect"], "high"), v
    moved = {m["param"]: m for m in c["refit"]}["effects.slip_joint.k1"]
    assert abs(moved["after"] - k1) <= 2 * moved["sigma"], moved
    assert abs(moved["moved_sigma"]) > 1 and "the joint refit moved effects.slip_joint.k1" \
        in v["reason"]
    assert abs(c["params"]["S1"] - 150.0) <= 2 * c["uncertainty"]["S1"], c
