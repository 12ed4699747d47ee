import numpy as np
import pytest

from atb_neck_ros.analysis.evaluation.channels import Channel
from atb_neck_ros.analysis.evaluation.metrics import failure_windows, sprague_geers


def test_sprague_geers_known_cases():
    t = np.linspace(0, 1, 2001)
    m = np.sin(2 * np.pi * 3 * t)
    assert sprague_geers(m, m) == pytest.approx({"M": 0.0, "P": 0.0, "C": 0.0}, abs=1e-12)
    s = sprague_geers(m, 1.5 * m)
    assert s["M"] == pytest.approx(0.5) and s["P"] == pytest.approx(0.0, abs=1e-7)
    q = sprague_geers(m, np.cos(2 * np.pi * 3 * t))        # 90° out of phase
    assert q["P"] == pytest.approx(0.5, abs=1e-3)


def test_failure_window_found_where_the_residual_is():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 1.0, 1e-3)
    meas = rng.normal(0, 0.2, len(t))
    pred = np.where((t > 0.5) & (t < 0.56), 5.0, 0.0)       # a 60 ms model error
    w = failure_windows(Channel("head_fz", "m/s²", t, meas, pred), 0.2, t_ref=0.3)
    assert w, "the error span was not found"
    assert w[0]["t_start"] == pytest.approx(200, abs=10) and w[0]["t_end"] == pytest.approx(
        260, abs=10)
    quiet = failure_windows(Channel("head_fz", "m/s²", t, meas, 0 * t), 0.2, t_ref=0.3)
    assert quiet == []                                       # noise alone: no window
