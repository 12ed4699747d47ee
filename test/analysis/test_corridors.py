"""Response corridors (analysis/cohort/corridors.py, ARCGen): a group without spread is its own
corridor; the corridor lies below and above the characteristic average in that order, as
wide at the peak as the peaks' own standard deviation (an independent statistic of the
curves); and the GPL-3.0 package is never imported with ours."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros.analysis.cohort import corridors
from atb_neck_ros.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
T = np.linspace(0.0, 0.2, 401)


def _bump(t):
    return np.exp(-((t - 0.1) / 0.03) ** 2) + 2.0 * t


def _group(spread):
    """Seven curves: a bump scaled by 1 + spread·e_k and shifted by spread·d_k (s)."""
    e = np.array([-0.06, 0.02, 0.05, -0.03, 0.01, 0.04, -0.03])
    d = np.array([0.3, -0.5, 0.2, 0.6, -0.2, -0.4, 0.1]) * 0.01
    return [(T, (1 + spread * ek) * _bump(T - spread * dk)) for ek, dk in zip(e, d)]


def test_identical_curves_are_their_own_corridor():
    c = corridors.corridor([(T, _bump(T))] * 7, "x", "G")
    for part in (c.average, c.lower, c.upper):
        np.testing.assert_array_equal(part, np.column_stack([T, _bump(T)]))
    assert c.n_curves == 7


def _half_width_at_peak(c):
    return c.upper[:, 1].max() - c.average[:, 1].max()


def test_lower_average_upper_in_order_and_as_wide_as_the_spread():
    pytest.importorskip("arcgen")
    group = _group(1.0)
    c = corridors.corridor(group, warp_points=0)
    # where both corridors exist, lower < average < upper
    t = c.average[:, 0]
    sel = (t > max(c.lower[0, 0], c.upper[0, 0])) & (t < min(c.lower[-1, 0], c.upper[-1, 0]))
    assert sel.sum() > 0.6 * len(t)             # they span most of the response
    lo = np.interp(t[sel], c.lower[:, 0], c.lower[:, 1])
    hi = np.interp(t[sel], c.upper[:, 0], c.upper[:, 1])
    assert np.all(lo < c.average[sel, 1]) and np.all(c.average[sel, 1] < hi)
    # ±1 SD: at the peak the half-width is the SD (ddof 1) of the seven peak values, to the
    # extraction grid (250 cells over the average's range ± 1.25 SD) and the peaks' spread
    # in arc length
    peaks = np.array([y.max() for _, y in group])
    sd = peaks.std(ddof=1)
    assert _half_width_at_peak(c) == pytest.approx(sd, rel=0.15)
    assert c.average[:, 1].max() == pytest.approx(peaks.mean(), abs=0.2 * sd)
    # the band holds the average and (at ±1 SD) part, not all, of the curves' samples
    assert c.inside(t[sel], c.average[sel, 1]).all()
    share = np.mean([c.inside(*g).mean() for g in group])
    assert 0.3 < share < 0.95


def test_missing_arcgen_is_one_line(monkeypatch):
    monkeypatch.setitem(sys.modules, "arcgen", None)        # import arcgen -> ImportError
    with pytest.raises(UserError) as e:
        corridors.corridor(_group(1.0))
    assert "\n" not in str(e.value) and "atb_neck_ros[corridors]" in str(e.value)


def test_the_gpl_package_is_not_imported_with_ours():
    code = ("import sys, atb_neck_ros, atb_neck_ros.analysis.cohort.corridors, "
            "atb_neck_ros.analysis.reporting.report, atb_neck_ros.cli, atb_neck_ros.design.plots; "
            "assert 'arcgen' not in sys.modules, 'arcgen imported'")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
