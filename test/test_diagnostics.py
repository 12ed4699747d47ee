"""The node's /diagnostics status assembled without ROS (diagnostics.py): its keys, the
level rule (limit exceeded, below warn_fraction, samples lost, two drive publishers) and the
key names the readers of a status share."""

import pytest

from atb_neck_ros import diagnostics as d
from atb_neck_ros.analysis.evaluation.running_error import RunningError, noise_values
from atb_neck_ros.injury import tolerance_set

TOL = tolerance_set("fmvss208_h3_50m")


def _status(**kw):
    errors = RunningError()
    args = dict(state="running", last_event="", counts=d.Counts(received=10),
                step_times_s=[1e-5, 3e-5], errors=errors, previous_pass=(0.0, 0, "", None),
                noise=noise_values(errors), effects="slip_joint", drive_topic="/seat/imu",
                model_changes=0, model_since_ns=0, model_change="", t_on=None, tol=TOL,
                warn_fraction=0.2)
    return d.status(**{**args, **kw})


def _margin(frac):
    """Margins at ``frac`` of every limit."""
    return (frac * TOL.compression_limit, 1000.0, frac * TOL.extension_limit,
            frac * TOL.nij_limit, frac * TOL.dri_limit)


def test_before_the_first_output_only_the_counters():
    level, message, kv = _status()
    assert (level, message) == (d.OK, "running")
    assert kv[d.SAMPLES_RECEIVED] == 10 and kv[d.STEP_TIME_MEAN_US] == "20.0"
    assert d.MARGIN_AXIAL_N not in kv and d.DRIVE_PUBLISHERS not in kv
    assert kv[d.ONSET_STAMP_S] == ""


@pytest.mark.parametrize("frac,level,words", [(0.5, d.OK, "running"),
                                              (0.1, d.WARN, "below warn_fraction"),
                                              (-0.01, d.ERROR, "limit exceeded")])
def test_level_from_the_margins(frac, level, words):
    got, message, kv = _status(margin=_margin(frac), nij=TOL.nij_limit * (1 - frac),
                               brinkley_beta=(("low", 0.1),))
    assert got == level and words in message
    assert float(kv[d.MARGIN_DRI]) == pytest.approx(frac * TOL.dri_limit, abs=1e-3)
    assert float(kv[d.DRI]) == pytest.approx((1 - frac) * TOL.dri_limit, abs=1e-3)
    assert kv[f"{d.BRINKLEY_BETA}low"] == "0.1000"


def test_lost_samples_and_two_drive_publishers_are_errors():
    level, message, _ = _status(counts=d.Counts(dropped=3), margin=_margin(0.5), nij=0.5)
    assert level == d.ERROR and message.startswith("3 drive samples lost before the model")
    level, message, kv = _status(drive_conflict="2 publishers on drive topic /seat/imu")
    assert level == d.ERROR and kv[d.DRIVE_PUBLISHERS] == message


def test_rejections_are_counted_per_reason():
    _, _, kv = _status(counts=d.Counts(rejected=3, rejected_by={"non_finite": 2, "huge": 1}))
    assert kv[f"{d.SAMPLES_REJECTED_BY}non_finite"] == 2 and kv[d.SAMPLES_REJECTED] == 3
