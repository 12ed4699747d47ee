"""ISO/TS 18571 on constructed cases with known behaviour, and parity with the OpenVT package
(objective-rating-metrics) to 0.01 on every sub-score when it is installed."""

import numpy as np
import pytest

from atb_neck_ros.analysis.evaluation.iso18571 import iso18571, rating_band

T = np.arange(0.0, 0.3, 1e-4)
BASE = np.sin(2 * np.pi * 5 * T) * np.exp(-3 * T) + 0.3 * np.exp(-((T - 0.1) / 0.02) ** 2)


def test_identical_curves_score_one():
    r = iso18571(BASE, BASE.copy())
    assert all(r[k] == 1.0 for k in ("corridor", "phase", "magnitude", "slope", "overall"))
    assert r["rating"] == "excellent"


def test_pure_time_shift_lowers_only_phase_and_corridor():
    shifted = np.interp(T - 0.004, T, BASE)
    r = iso18571(BASE, shifted)
    assert r["phase"] < 0.99 and r["corridor"] < 0.99
    assert r["magnitude"] == pytest.approx(1.0, abs=0.02)
    assert r["slope"] == pytest.approx(1.0, abs=0.05)
    assert r["shift_ms"] == pytest.approx(-4.0, abs=0.2) or r["shift_ms"] == pytest.approx(4.0, abs=0.2)


def test_pure_scaling_lowers_magnitude_not_phase():
    r = iso18571(BASE, 1.2 * BASE)
    assert r["phase"] == 1.0
    # DTW aligns samples of equal value, so the warped L1 error is below the plain 20 %
    assert r["magnitude"] < 0.95
    assert iso18571(BASE, 1.5 * BASE)["magnitude"] < r["magnitude"]


def test_bands():
    assert [rating_band(x) for x in (0.95, 0.9, 0.7, 0.3)] == ["excellent", "good", "fair",
                                                                "poor"]


def _remembered(rating):
    """``rating(ndigits)`` computed once per ``ndigits`` (positional or keyword)."""
    memo = {}

    def once(ndigits=3):
        if ndigits not in memo:
            memo[ndigits] = rating(ndigits)
        return memo[ndigits]
    return once


def test_parity_with_openvt_package():
    orm = pytest.importorskip("objective_rating_metrics.rating")
    rng = np.random.default_rng(0)
    cases = [np.interp(T - 0.004, T, BASE), 1.2 * BASE,
             0.9 * np.interp(T + 0.006, T, BASE) + 0.02 * rng.normal(size=len(T)).cumsum() / 50,
             BASE + 0.05 * np.sin(2 * np.pi * 40 * T)]
    for cmp_ in cases:
        mine = iso18571(BASE, cmp_)
        lib = orm.ISO18571(np.c_[T, BASE], np.c_[T, cmp_])
        # its overall_rating computes the four sub-ratings again (their DTW: seconds each);
        # each asked once and remembered on the instance, its own code then combines them
        for name in ("corridor_rating", "phase_rating", "magnitude_rating", "slope_rating"):
            setattr(lib, name, _remembered(getattr(lib, name)))
        ref = {"corridor": lib.corridor_rating(-1), "phase": lib.phase_rating(-1),
               "magnitude": lib.magnitude_rating(-1), "slope": lib.slope_rating(-1),
               "overall": lib.overall_rating(-1)}
        for k, v in ref.items():
            assert mine[k] == pytest.approx(float(v), abs=0.01), k
