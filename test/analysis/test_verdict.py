"""The verdict's two questions answered apart (`analysis/identification/verdict.py`): which effect
is next and how sure (`missing_effect`, `confidence`), and is anything left (`complete`).

- The misfit scale of a likelihood ratio against its analytic value for autocorrelated noise.
- A record whose named effect is clear but whose residual is not the noise (a held-out neck
  pitch with its joint stop — a parameter the fit leaves at its default — elsewhere): the
  effect is named, not ambiguous, and the record is said to be incomplete.
- Physics outside the library (a DAQ low-pass on the head channels of a record with no
  missing library effect) is never `high`, and the DAQ-filter rival finds its corner.

Bags come from the independent generator (`heldout.py`); only the assertions read the truths.
"""

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.signal import butter, lfilter

from atb_neck_ros import bagio, config
from atb_neck_ros.analysis.identification.diagnosis import diagnose
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.analysis.identification.verdict import andrews_lags, misfit_scale

from . import heldout

ROOT = Path(__file__).resolve().parents[2]
CASES = {c[0]: c for c in heldout.CASES}


def _cfg():
    return replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")


def _ar1(n, rho, seed):
    rng = np.random.default_rng(seed)
    e = rng.normal(0.0, 1.0, n + 500)
    return lfilter([1.0], [1.0, -rho], e)[500:]


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.8])
def test_misfit_scale_is_the_long_run_variance_ratio_of_ar1_noise(rho):
    """One fitted mean (J = 1) on AR(1) noise: the LR of the mean is (1 + ρ)/(1 − ρ) times a
    white χ²₁ (the long-run over the marginal variance). The Bartlett estimate with weights
    1 − j/M (M = L + 1) has relative bias −2ρ/((1 − ρ²)M) (−Σ|j|Γⱼ/M over the long-run
    variance) and relative SD √(4M/3n) (∫k² = 2/3 for the Bartlett kernel; Andrews 1991,
    Econometrica 59:817); the estimate lies within 3 SD of that."""
    n = 20000
    x = _ar1(n, rho, seed=3)
    r = x - x.mean()                     # the residual of the fitted mean
    prob = SimpleNamespace(n=n, chans=[("head_fz", np.arange(n), None, 1.0)],
                           residual=lambda spec: r)
    fit_ = SimpleNamespace(jac=np.ones((n, 1)), n=n, k=1, spec=None)
    L = andrews_lags(r[:, None])
    truth = (1 + rho) / (1 - rho)
    M = L + 1
    expected = truth * (1 - 2 * rho / ((1 - rho * rho) * M))
    sd = truth * np.sqrt(4 * M / (3 * n))
    c = misfit_scale(prob, fit_, [0])
    assert abs(c - max(expected, 1.0)) <= 3 * sd, (c, expected, sd, L)


def _neck_with_stop(path):
    """Held-out neck pitch (S1 400, V1 2 as the single-effect case) whose joint stop sits at
    0.1 rad with S2 8000 N·m/rad²: the library's neck_pitch fits S1, V1, V2 and leaves its
    stop at the default (0.436 rad, 1854.54), so the residual after it cannot be the noise."""
    _, _, params, pulse = CASES["neck"]
    return heldout.make_bag(path, "neck_pitch", dict(params, S5=0.1, S2=8000.0), pulse,
                            heldout.HEAD_SIGMA, seed=1)


def test_a_clear_next_effect_is_named_even_when_the_record_is_not_complete(tmp_path):
    truth = _neck_with_stop(tmp_path / "neck_stop")
    d = diagnose(run(_cfg(), tmp_path / "neck_stop"), progress=lambda m: None)
    v = d["verdict"]
    print(v["reason"])
    assert v["missing_effect"] == truth["effect"], v
    assert v["confidence"] == "high", v
    assert v["complete"] is False and "not the noise" in v["complete_reason"], v
    assert v["evidence_scale_kind"] == "misfit" and v["evidence_scale"] > 1.0, v
    assert "not complete:" in v["reason"]


def _daq_bag(src_path, path, fc_hz, order=2):
    """A copy of ``src_path`` whose head IMU (both accelerometers and the gyro) went through a
    causal Butterworth low-pass at ``fc_hz``, started at the first sample's value."""
    src = bagio.read_bag(src_path)
    seat, head = src.get("/seat/imu"), src.get("/head/imu")
    fs = 1.0 / np.median(np.diff(head.t))
    b, a = butter(order, fc_hz / (fs / 2))
    lin, ang = head.values["lin"].copy(), head.values["ang"].copy()
    for col, k in ((lin, 0), (lin, 2), (ang, 1)):
        col[:, k] = lfilter(b, a, col[:, k] - col[0, k]) + col[0, k]
    bagio.write_sensor_bag(path, {
        "/seat/imu": (seat.t, seat.values["lin"], seat.values["ang"], "seat"),
        "/head/imu": (head.t, lin, ang, "head")},
        custom={"test_time_zero_ns": src.custom["test_time_zero_ns"]})
    return path


def test_a_daq_filter_outside_the_library_is_never_high(tmp_path):
    """No library effect is missing; the head channels went through a 100 Hz DAQ low-pass.
    Not `high`, not complete, and the DAQ-filter rival finds the corner within 15 %."""
    _, effect, params, pulse = CASES["none"]
    heldout.make_bag(tmp_path / "plain", effect, params, pulse, heldout.HEAD_SIGMA, seed=5)
    path = _daq_bag(tmp_path / "plain", tmp_path / "daq", 100.0)
    d = diagnose(run(_cfg(), path), progress=lambda m: None)
    v = d["verdict"]
    print(v["reason"])
    assert v["confidence"] != "high", v
    assert v["complete"] is False, v
    daq = [a for a in d["outside_library"] if "DAQ filter" in a["rival"]]
    assert daq and abs(daq[0]["params"]["corner_hz"] - 100.0) <= 15.0, d["outside_library"]
