"""The node's live error figures in units of the residual's noise floor
(analysis/evaluation/running_error.py), against white noise of known σ: the floor recovers σ, a
pure-noise residual scores 1, a known offset scores √(1 + (b/σ)²)."""

import math

import numpy as np

from atb_neck_ros.analysis.evaluation.running_error import RunningError, noise_values

SIGMA = (0.3, 0.2, 0.005)          # head_fx, head_fz m/s², head_rate rad/s
N_QUIET, N_ACTIVE = 2000, 3000


def _feed(err, rng, offset=(0.0, 0.0, 0.0), rate_measured=True, t0=0.0):
    for k in range(N_QUIET + N_ACTIVE):
        ns = int(round((t0 + k * 1e-3) * 1e9))
        meas = [9.81, 9.81, 0.1 if rate_measured else 0.0]
        if not rate_measured:
            pred = [m + rng.normal(0, s) for m, s in zip(meas[:2], SIGMA[:2])] + [0.0]
        else:
            pred = [m + rng.normal(0, s) for m, s in zip(meas, SIGMA)]
        active = k >= N_QUIET
        if active:
            pred = [p + b for p, b in zip(pred, offset)]
        err.add_measured(ns, meas)
        err.add_predicted(ns, pred, active)


def test_floor_is_the_residual_noise_and_pure_noise_scores_one():
    err = RunningError()
    assert noise_values(err)["error_over_noise_combined"] == "n/a"       # never NaN
    _feed(err, np.random.default_rng(1))
    floor = err.noise_floor()
    # σ from 2000 first differences: relative standard error ≈ 2 %; 8 % is 4 SE
    for got, want in zip(floor, SIGMA):
        assert abs(got / want - 1) < 0.08, (got, want)
    ratios, combined = err.over_noise()
    for r in ratios:                       # RMS of 3000 samples of the same noise: SE ≈ 1.3 %
        assert abs(r - 1) < 0.1
    assert abs(combined - 1) < 0.1
    v = noise_values(err, combined_previous=2.5)
    assert float(v["error_over_noise_head_z"]) == round(ratios[1], 3)
    assert v["error_over_noise_combined_previous_pass"] == "2.500"


def test_known_offset_and_an_unmeasured_channel():
    err = RunningError()
    b = 3.0 * SIGMA[1]
    _feed(err, np.random.default_rng(2), offset=(0.0, b, 0.0), rate_measured=False)
    ratios, combined = err.over_noise()
    assert ratios[2] is None                         # no gyro: no floor, not in the combined
    assert abs(ratios[1] / math.sqrt(1 + 9) - 1) < 0.08
    assert abs(combined / math.sqrt((ratios[0] ** 2 + ratios[1] ** 2) / 2) - 1) < 1e-12
    assert noise_values(err)["error_over_noise_head_pitch_rate"] == "n/a"


def test_a_pass_that_starts_after_onset_has_no_floor():
    err = RunningError()
    for k in range(100):
        err.add_measured(k * 1_000_000, (1.0, 1.0, 0.1))
        err.add_predicted(k * 1_000_000, (1.1, 1.1, 0.1), True)
    assert err.noise_floor() == [None, None, None]
    assert err.over_noise() == ([None, None, None], None)
