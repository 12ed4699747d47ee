"""The residual signature (docs/design.md §7.3) and the sensor-mount bags: the signature names a hidden
mount's frequency and damping; the library alone does not claim it with high confidence; the
example plugin does, and its fitted config cuts the head-z error. Only assertions read the
test-only manifests. (hidden_mount_40 is the README tutorial's bag: test_readme_tutorial.)"""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.identification.diagnosis import structured_channels
from atb_neck_ros.analysis.identification.fitting import make_problem
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.analysis.identification.signature import residual_signature

from .test_hidden_effects import ring_bag
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
MOUNTS = ROOT / "test" / "data" / "hidden_mount"
HIDDEN = ROOT / "test" / "data" / "hidden"
L7_SLIP = ROOT / "config" / "l7_slip.yaml"
PLUGIN = ROOT / "examples" / "effects" / "sensor_mount.py"
FREQ_REL, ZETA_ABS = 0.15, 0.1          # the tolerances


def _truth(d):
    return yaml.safe_load((d / "manifest.yaml").read_text())


def _seat_cfg():
    return replace(config.load(L7_SLIP), drive_topic="/seat/imu")


def assert_names_the_mount(entry, truth):
    f_true = truth["params"]["omega"] / (2 * np.pi)
    assert entry["channel"] == "head_fz" and entry["hint_rests_on"] == "transfer", entry
    assert abs(entry["frequency_hz"] - f_true) <= FREQ_REL * f_true, entry
    assert abs(entry["damping_ratio"] - truth["params"]["zeta"]) <= ZETA_ABS, entry
    assert f"{entry['frequency_hz']:.0f} Hz" in entry["hint"]


@pytest.mark.parametrize("name", ["hidden_mount_25", "hidden_mount_40", "hidden_mount_60"])
def test_mount_without_the_plugin(name):
    """Not claimed with high confidence by library effects; the signature names the mount."""
    p = _cli("diagnose", MOUNTS / name, "--config", L7_SLIP, "--drive", "/seat/imu", "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    d = json.loads(p.stdout)
    assert d["verdict"]["confidence"] != "high", d["verdict"]
    assert d["residual_signature"], "an unexplained residual must have a signature"
    assert_names_the_mount(d["residual_signature"][0], _truth(MOUNTS)[name])


@pytest.mark.parametrize("name", ["hidden_mount_25", "hidden_mount_40", "hidden_mount_60"])
def test_mount_with_the_plugin_named_high_and_error_falls(name, tmp_path):
    out = tmp_path / "fitted.yaml"
    p = _cli("--plugin", PLUGIN, "diagnose", MOUNTS / name, "--config", L7_SLIP, "--drive",
             "/seat/imu", "--json", "--write-config", out)
    assert p.returncode == 0, p.stderr[-2000:]
    d = json.loads(p.stdout)
    assert d["verdict"]["missing_effect"] == _truth(MOUNTS)[name]["effect"] == "sensor_mount"
    assert d["verdict"]["confidence"] == "high", d["verdict"]
    assert d["residual_signature"] == []          # consistent with the noise: nothing left
    before = compare(run(_seat_cfg(), MOUNTS / name))["channels"]["head_fz"]["rms"]
    after = compare(run(config.load(out), MOUNTS / name))["channels"]["head_fz"]["rms"]
    assert after <= 0.5 * before, (before, after)


@pytest.mark.parametrize("name", list(_truth(MOUNTS)))
def test_transfer_view_from_the_config_names_every_mount(name):
    """The transfer view from the config's own prediction (l7_slip): the mount's ω and ζ."""
    sig = _signature(_seat_cfg(), MOUNTS / name)
    assert_names_the_mount(sig[0], _truth(MOUNTS)[name])
    assert sig[0]["views"]["transfer"]["explained_fraction"] >= 0.9


def _signature(cfg, bag):
    problem = make_problem(run(cfg, bag))
    return residual_signature(problem, cfg.spec, structured_channels(problem, cfg.spec))


@pytest.mark.parametrize("name", [n for n, v in _truth(HIDDEN).items()])
def test_no_resonance_named_without_a_mount(name):
    """Hidden library effects (and none): with the true model nothing is left that a filter
    between predicted and measured explains; with the baseline neither, except where the
    missing effect is itself such a filter (seat_coupling, between drive and body)."""
    truth = _truth(HIDDEN)[name]
    cfg = _seat_cfg()
    specs = [cfg.spec.with_effect(truth["effect"], truth["params"])] if truth["effect"] else []
    if truth["effect"] != "seat_coupling":
        specs.append(cfg.spec)
    for spec in specs:
        sig = _signature(cfg.with_spec(spec), HIDDEN / name)
        assert not [e for e in sig if e["hint_rests_on"] == "transfer"], sig


def test_a_ring_added_to_the_measurement_is_the_residual_view(tmp_path):
    """A 28 Hz damped ring added to head z (no filter of the prediction makes it): the residual
    view finds it (ζ = 1/(τ·2π·28 Hz) = 0.095 for the 60 ms decay), the transfer view does not."""
    sig = _signature(_seat_cfg(), ring_bag(tmp_path / "ring"))
    e = sig[0]
    assert e["channel"] == "head_fz" and e["hint_rests_on"] == "residual", e
    assert e["views"]["transfer"] is None
    assert abs(e["frequency_hz"] - 28.0) <= FREQ_REL * 28.0
    assert abs(e["damping_ratio"] - 1 / (0.06 * 2 * np.pi * 28)) <= ZETA_ABS


def test_consistent_residual_has_an_empty_signature():
    cfg = _seat_cfg()
    problem = make_problem(run(cfg, HIDDEN / "hidden_none"))
    assert residual_signature(problem, cfg.spec, ()) == []


def test_report_shows_the_residual_spectrum_beside_its_time_history():
    from atb_neck_ros.analysis.identification.results import Diagnosis
    from atb_neck_ros.analysis.reporting.report import _plot_signature
    cfg = _seat_cfg()
    problem = make_problem(run(cfg, MOUNTS / "hidden_mount_40"))
    sig = residual_signature(problem, cfg.spec, structured_channels(problem, cfg.spec))
    html = _plot_signature(Diagnosis({"residual_signature": sig}, fits={}, problem=problem,
                                     chain_spec=cfg.spec))
    assert html.count("<img") == len(sig) >= 1 and "hint rests on: transfer" in html
    assert _plot_signature(Diagnosis({"residual_signature": []}, fits={}, problem=problem,
                                     chain_spec=cfg.spec)) == ""
