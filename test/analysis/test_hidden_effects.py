"""The mission's acceptance test: diagnose names the hidden effect, adding it makes the error
fall. Only the assertions read the truth manifest."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import bagio, config
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.identification.diagnosis import diagnose
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.errors import UserError
from atb_neck_ros.model import G
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
HIDDEN = ROOT / "test" / "data" / "hidden"
L7_SLIP = ROOT / "config" / "l7_slip.yaml"


def _truth():
    return yaml.safe_load((HIDDEN / "manifest.yaml").read_text())


def _seat_cfg():
    return replace(config.load(L7_SLIP), drive_topic="/seat/imu")


@pytest.mark.parametrize("name", [n for n, v in _truth().items() if v["effect"]])
@pytest.mark.readme("atb-neck diagnose")
def test_hidden_effect_named_high_and_error_falls(name, tmp_path):
    out_cfg = tmp_path / "fitted.yaml"
    p = _cli("diagnose", HIDDEN / name, "--config", L7_SLIP, "--drive", "/seat/imu", "--json",
             "--write-config", out_cfg)
    assert p.returncode == 0, p.stderr[-2000:]
    d = json.loads(p.stdout)
    assert set(d) >= {"baseline", "failure_windows", "candidates", "verdict"}
    assert d["verdict"]["missing_effect"] == _truth()[name]["effect"]          # the truth
    assert d["verdict"]["confidence"] == "high", d["verdict"]
    before = compare(run(_seat_cfg(), HIDDEN / name))["channels"]["head_fz"]["rms"]
    fitted = replace(config.load(out_cfg), drive_topic="/seat/imu")
    after = compare(run(fitted, HIDDEN / name))["channels"]["head_fz"]["rms"]
    assert after <= 0.5 * before


def test_no_hidden_effect_gives_none():
    d = diagnose(run(_seat_cfg(), HIDDEN / "hidden_none"), progress=lambda m: None)
    assert _truth()["hidden_none"]["effect"] is None
    assert d["verdict"]["confidence"] == "none" and d["verdict"]["missing_effect"] is None


def ring_bag(path):
    """hidden_none with a 28 Hz ring (60 ms decay) added to head z from 20 ms after impact."""
    src = bagio.read_bag(HIDDEN / "hidden_none")
    seat, head = src.get("/seat/imu"), src.get("/head/imu")
    tau = head.t - src.t_zero
    ring = np.where(tau > 0.02, 2.0 * G * np.exp(-(tau - 0.02) / 0.06)
                    * np.sin(2 * np.pi * 28 * (tau - 0.02)), 0.0)
    lin = head.values["lin"].copy()
    lin[:, 2] += ring
    bagio.write_sensor_bag(path, {
        "/seat/imu": (seat.t, seat.values["lin"], seat.values["ang"], "seat"),
        "/head/imu": (head.t, lin, head.values["ang"], "head")},
        custom={"test_time_zero_ns": src.custom["test_time_zero_ns"]})
    return path


def test_physics_outside_the_library_is_not_named_high(tmp_path):
    """A measured head z with a 28 Hz damped ring after impact (say, a loose bite block): no
    library effect makes it, so nothing may be named with high confidence."""
    d = diagnose(run(_seat_cfg(), ring_bag(tmp_path / "ring")), progress=lambda m: None)
    assert d["verdict"]["confidence"] != "high", d["verdict"]


def test_missing_measured_topic_and_nothing_left(tmp_path):
    src = bagio.read_bag(HIDDEN / "hidden_none")
    seat = src.get("/seat/imu")
    bagio.write_sensor_bag(tmp_path / "nohead",
                           {"/seat/imu": (seat.t, seat.values["lin"], None, "seat")})
    p = _cli("diagnose", tmp_path / "nohead", "--config", L7_SLIP, "--drive", "/seat/imu",
             "--json")
    assert p.returncode == 2 and "/head/imu" in p.stderr and "Traceback" not in p.stderr
    full = tmp_path / "full.yaml"
    from atb_neck_ros.model.effects import REGISTRY
    body = "".join(f"      {n}: {{enabled: true}}\n" for n in REGISTRY)
    full.write_text(f"atb_neck:\n  ros__parameters:\n    drive_topic: /seat/imu\n"
                    f"    effects:\n{body}")
    p = _cli("diagnose", HIDDEN / "hidden_none", "--config", full, "--json")
    assert p.returncode == 2 and "nothing left to test" in p.stderr
