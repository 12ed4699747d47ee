"""--json means one thing on every analysis command (one JSON object on stdout, nothing else
there), and no command writes over the user's config unless told to (`fit --in-place`); a
written config says at its top what it was made from and keeps the input's comments."""

import json
from pathlib import Path

import pytest

from atb_neck_ros import config
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
HIDDEN = ROOT / "test" / "data" / "hidden"
OFF = ("# my lab's slip model, k1 from the 2019 drop series\n"
       "atb_neck:\n  ros__parameters:\n    drive_topic: /seat/imu   # carriage IMU\n"
       "    effects:\n      slip_joint: {enabled: true, k1: 11383.0, c1: 262.690}\n"
       "      slip_hardening: {enabled: true, k2: 689476.0}\n")


def _fit(cfg, *extra):
    return _cli("fit", HIDDEN / "hidden_none", "--config", cfg, "--params",
                "effects.slip_joint.k1", *extra)


@pytest.mark.readme("atb-neck fit")
def test_fit_leaves_the_config_alone_unless_told(tmp_path):
    cfg = tmp_path / "off.yaml"
    cfg.write_text(OFF)
    before = cfg.read_bytes()
    p = _fit(cfg, "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    assert cfg.read_bytes() == before                          # byte-identical
    assert "no config written" in p.stderr and "--in-place" in p.stderr
    doc = json.loads(p.stdout)                                 # stdout is the JSON alone
    assert doc["parameters"] == ["effects.slip_joint.k1"]
    k1 = doc["values"][0]
    assert k1 == pytest.approx(8756.34, rel=0.01)

    out = tmp_path / "fitted.yaml"
    p = _fit(cfg, "-o", out)
    assert p.returncode == 0 and cfg.read_bytes() == before
    text = out.read_text()
    assert text.startswith(f"# made from {cfg}: refit by atb-neck fit on")
    assert "# comments of" in text and "my lab's slip model" in text and "carriage IMU" in text
    assert config.load(out).spec.effects["slip_joint"]["k1"] == pytest.approx(k1, rel=1e-6)

    p = _fit(cfg, "--in-place")
    assert p.returncode == 0, p.stderr[-2000:]
    assert config.load(cfg).spec.effects["slip_joint"]["k1"] == pytest.approx(k1, rel=1e-6)
    assert "my lab's slip model" in cfg.read_text()

    p = _fit(cfg, "-o", out, "--in-place")                     # one or the other
    assert p.returncode == 2 and "not allowed with" in p.stderr


@pytest.mark.readme("atb-neck ladder")
def test_ladder_json_is_one_object(tmp_path):
    p = _cli("ladder", HIDDEN / "hidden_none", "--config", ROOT / "config" / "l7_slip.yaml",
             "--drive", "/seat/imu", "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads(p.stdout)
    assert [st["added"] for st in doc["steps"]] == [None]      # l7_slip is the truth here
    assert doc["stop"].startswith("verdict none")
    assert doc["final_config"]["effects.slip_joint.enabled"] is True


@pytest.mark.readme("atb-neck report")
def test_report_json_says_what_it_wrote_and_concluded(tmp_path):
    out = tmp_path / "r.html"
    p = _cli("report", HIDDEN / "hidden_none", "--config", ROOT / "config" / "l7_slip.yaml",
             "--drive", "/seat/imu", "-o", out, "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads(p.stdout)
    assert doc["output"] == str(out) and out.stat().st_size > 10_000
    assert doc["verdict"]["confidence"] == "none" and doc["unmeasured"] == []
    assert set(doc["iso18571"]) == {"head_fx", "head_fz", "head_rate"}
