"""SAE J211 → REP-103 axes, units, the gravity decision, resampling: against the definitions
and against signal-processing facts (a tone above the new Nyquist rate must not alias)."""

import numpy as np
import pytest

from atb_neck_ros.errors import UserError
from atb_neck_ros.importers import conventions as cv
from atb_neck_ros.model import G


@pytest.mark.parametrize("value, unit, field, si", [
    (1.0, "g", "linear_acceleration", 9.80665),
    (2.0, "m/s^2", "linear_acceleration", 2.0),
    (2.0, "m/(s*s)", "linear_acceleration", 2.0),
    (180.0, "deg/s", "angular_velocity", np.pi),
    (1.5, "rad/s", "angular_velocity", 1.5),
    (25.4, "mm", "point", 0.0254),
    (1.0, "in", "point", 0.0254),
])
def test_units_to_si(value, unit, field, si):
    assert cv.to_si([value], unit, field, "ch")[0] == pytest.approx(si, rel=1e-12)


def test_unit_of_the_wrong_kind_or_unknown_is_one_line():
    with pytest.raises(UserError, match="not a unit of angular_velocity"):
        cv.to_si([1.0], "g", "angular_velocity", "11HEAD0000H3AVYA")
    with pytest.raises(UserError, match="11HEAD0000H3DSXA: unknown unit 'furlong'"):
        cv.to_si([1.0], "furlong", "point", "11HEAD0000H3DSXA")


def test_j211_to_rep103_is_the_180_degree_rotation_about_x():
    # R_x(180°) = diag(1, -1, -1): a vector forward-right-down is forward-left-up negated
    v = np.array([1.0, 2.0, 3.0])
    r = np.diag([1.0, -1.0, -1.0]) @ v
    assert [cv.j211_to_rep103(a, [v[k]])[0] for k, a in enumerate("xyz")] == list(r)
    # a proper rotation: right-handedness kept (det +1), so angular velocity maps the same way
    assert np.linalg.det(np.diag([1.0, -1.0, -1.0])) == pytest.approx(1.0)


def _levels(seated, free, n=1000):
    return np.r_[np.full(n // 2, seated), np.full(n // 2, free)] + \
        np.random.default_rng(0).normal(0, 0.02, n)


@pytest.mark.parametrize("z, expect", [
    (_levels(1.0, 1.0), "included"),      # static 1 G, specific force
    (_levels(0.0, 0.0), "removed"),       # static, offset removed
    (_levels(1.0, 0.0), "included"),      # drop: seated 1 G, then free fall reads 0
    (_levels(0.0, -1.0), "removed"),      # drop: seated 0, free fall -1 G (the thesis's data)
])
def test_gravity_decision_from_pre_impact_levels(z, expect):
    d = cv.decide_gravity({"/seat/imu z": z})
    assert d.source == expect and "/seat/imu z" in d.reason


def test_gravity_undecidable_or_forced():
    with pytest.raises(UserError, match="cannot decide gravity.*--gravity"):
        cv.decide_gravity({"/seat/imu z": _levels(0.5, 0.5)})
    assert cv.decide_gravity({"/seat/imu z": _levels(0.5, 0.5)}, "included").source == "included"
    with pytest.raises(UserError, match="needs a vertical"):
        cv.decide_gravity({})


def test_gravity_in_a_pitched_frame():
    g = cv.gravity_in_frame(np.radians([0.0, 90.0]))
    assert g[0] == pytest.approx([0.0, 0.0, G])
    # pitched 90° forward (face down): the up-vector points along the head's −x
    assert g[1] == pytest.approx([-G, 0.0, 0.0], abs=1e-12)


def test_resampling_keeps_the_band_and_does_not_alias():
    fs, fo = 10000.0, 1000.0
    t = np.arange(0, 1.0, 1 / fs)
    inband = np.sin(2 * np.pi * 30 * t)
    tone = np.sin(2 * np.pi * 2900 * t)        # above the new Nyquist (500 Hz): folds to 100 Hz
    to, y = cv.resample_uniform(0.0, fs, inband + tone + G, fo)
    assert np.diff(to) == pytest.approx(np.full(len(to) - 1, 1 / fo))
    mid = slice(50, -50)
    err = y[mid] - (np.sin(2 * np.pi * 30 * to[mid]) + G)
    # taking every 10th sample would leave it at 100 Hz with RMS 0.71; the FIR must cut it
    assert np.sqrt(np.mean(err ** 2)) < 0.01
    # a zero-padded FIR would pull the end samples to ≈ G/2; padtype="line" keeps the level
    assert abs(y[0] - G) < 0.02 * G and abs(y[-1] - G) < 0.02 * G


def test_a_record_without_pre_impact_samples_says_so_never_nan():
    """A record that starts at its impact has no pre-impact samples: the reason says so (it
    printed "mean +nan G, at -1 G nan %"), and auto cannot decide, in one line."""
    import numpy as np
    import pytest
    from atb_neck_ros.errors import UserError
    from atb_neck_ros.importers import conventions as cv
    d = cv.decide_gravity({"seat z": np.array([])}, "removed")
    assert "no pre-impact samples" in d.reason and "nan" not in d.reason
    with pytest.raises(UserError, match="no pre-impact samples"):
        cv.decide_gravity({"seat z": np.array([])}, "auto")
    assert cv.pre_impact_levels(np.array([1.0, 1.1]))["n"] == 2
