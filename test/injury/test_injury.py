import math

import numpy as np
import pytest

from atb_neck_ros.injury import MODES, dri, margins, nij, nij_risk, tolerance_set
from atb_neck_ros.model import G

TOL = tolerance_set("fmvss208_h3_50m")


def test_dri_step_overshoot():
    z = 0.224
    t = np.arange(0.0, 0.4, 1e-4)
    f = np.where(t >= 0.05, 2 * G, G)                # 1 G step in z̈_seat
    assert dri(t, f)[0] == pytest.approx(1 + math.exp(-z * math.pi / math.sqrt(1 - z * z)),
                                         rel=1e-3)
    assert dri(t, f)[0] == pytest.approx(1.486, abs=1e-3)


def test_dri_short_impulse():
    t = np.arange(0.0, 0.3, 1e-4)
    dv = 2.0
    f = np.where((t >= 0.05) & (t < 0.051), G + dv / 0.001, G)
    assert dri(t, f)[0] == pytest.approx(3.96 * dv, rel=5e-3)


def test_dri_independent_of_sample_rate():
    vals = []
    for fs in (500, 1000, 10000):
        t = np.arange(0.0, 0.4, 1.0 / fs)
        f = G + 10 * G * np.where((t > 0.1) & (t < 0.2), np.sin(np.pi * (t - 0.1) / 0.1) ** 2, 0)
        vals.append(dri(t, f)[0])
    assert max(vals) / min(vals) - 1 < 5e-3


@pytest.mark.parametrize("fz,my,mode", [(1000, 50, "TF"), (1000, -50, "TE"),
                                        (-1000, 50, "CF"), (-1000, -50, "CE")])
def test_nij_modes_and_formula(fz, my, mode):
    value, m = nij(fz, my, TOL)
    assert MODES[int(m)] == mode
    fzc = 6806.0 if fz > 0 else 6160.0
    myc = 310.0 if my > 0 else 135.0
    assert float(value) == pytest.approx(abs(fz) / fzc + abs(my) / myc)


def test_margins_change_sign_at_the_limit():
    fz = np.array([-3999.0, -4001.0, 4169.0, 4171.0])
    axial, _, _, _ = margins(0 * fz, fz, 0 * fz, TOL)
    assert list(np.sign(axial)) == [1, -1, 1, -1]
    my = np.array([309.0, 311.0, -134.0, -136.0])
    _, _, moment, nm = margins(0 * my, 0 * my, my, TOL)
    assert list(np.sign(moment)) == [1, -1, 1, -1]
    assert list(np.sign(nm)) == [1, -1, 1, -1]          # pure moment: Nij = 1 at intercept


def test_parr_risk_curve():
    tol = tolerance_set("aviation_parr2013")
    assert float(nij_risk(1.0, tol)) == pytest.approx(1 / (1 + math.exp(5.2545 - 4.1)))
    assert nij_risk(1.0, TOL) is None


def test_newton_check_on_the_l7_bag():
    """L7 bag, l7_slip (head pitch locked): upper-neck axial force = −m_head·f_head,z at every
    sample, to 0.1 % (signs and units of the load)."""
    from pathlib import Path

    from atb_neck_ros import config
    from atb_neck_ros.analysis.evaluation.runs import run
    from atb_neck_ros.model import L7
    root = Path(__file__).resolve().parents[2]
    r = run(config.load(root / "config" / "l7_slip.yaml"), root / "bags" / "l7_drop_10g")
    res = r.result
    assert np.allclose(res.neck_fz, -L7.head_mass * res.head_fz, rtol=1e-3, atol=1e-6)
    assert res.neck_fz.min() < -800.0                              # compression at the peak


def test_batch_dri_one_pass_equals_the_streaming_filter():
    """dri() on a uniformly sampled record (one pass in the filter's eigenbasis) gives the
    streaming DRIFilter's δ and running DRI to rounding; a jittered clock takes the loop."""
    import numpy as np

    from atb_neck_ros.injury.dri import DRIFilter, dri
    rng = np.random.default_rng(3)
    for t in (np.arange(0, 2.0, 1e-3), np.cumsum(rng.uniform(5e-4, 1.5e-3, 2000))):
        f = 9.80665 + 80 * np.sin(5 * t) ** 8 + rng.normal(0, 1, len(t))
        value, t_max, delta, running = dri(t, f)
        filt, want_d, want_r = DRIFilter(), [], []
        for tk, fk in zip(t.tolist(), f.tolist()):
            want_r.append(filt.step(tk, fk))
            want_d.append(filt._x[0])
        assert abs(value - filt.value) <= 1e-12 * filt.value
        assert np.abs(delta - want_d).max() <= 1e-12 * np.abs(want_d).max()
        assert np.abs(running - want_r).max() <= 1e-12 * max(want_r)
