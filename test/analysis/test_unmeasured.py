"""What a record's missing axes hide (analysis.evaluation.unmeasured), and numbers for people
(analysis.reporting.wording): pure functions on small hand-made inputs."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from atb_neck_ros.analysis.reporting.wording import explained_words, with_sigma
from atb_neck_ros.analysis.evaluation.unmeasured import (MARK, gaps, marked, not_judged,
                                                         not_scored, words)


class _Imu:
    """An IMU series as a bag holds it: noise on every axis, or a gyro of zeros."""
    msgtype = "sensor_msgs/msg/Imu"

    def __init__(self, gyro=True):
        rng = np.random.default_rng(0)
        self.values = {"lin": rng.normal(size=(50, 3)),
                       "ang": rng.normal(size=(50, 3)) if gyro else np.zeros((50, 3))}

    def __len__(self):
        return len(self.values["lin"])


def _bag(custom=None, gyro=True):
    return SimpleNamespace(custom=custom or {},
                           series={"/seat/imu": _Imu(gyro), "/head/imu": _Imu(gyro)})


def test_words():
    assert words("/seat/imu linear_acceleration.x") == "seat x"
    assert words("/head/imu angular_velocity.y") == "head pitch rate"


def test_a_complete_record_has_no_gaps():
    assert gaps(_bag(), "/seat/imu") == []


def test_missing_drive_x_hides_the_pitch_joints():
    g = gaps(_bag({MARK: json.dumps(["/seat/imu linear_acceleration.x"])}), "/seat/imu")
    assert not_scored(g) == {"head_fx", "head_rate"}
    assert not_judged(g) == {"neck_pitch", "head_pitch", "chin_chest", "flexion_hysteresis", "extensor_reflex"}  # the joints and what acts through them
    # the same axis of a topic that is not the drive hides nothing
    assert gaps(_bag({MARK: json.dumps(["/seat/imu linear_acceleration.x"])}),
                "/chest/imu") == []


def test_head_axes_are_not_scored_and_both_pitch_channels_gone_hide_the_joints():
    one = gaps(_bag({MARK: json.dumps(["/head/imu linear_acceleration.x"])}), "/seat/imu")
    assert not_scored(one) == {"head_fx"} and not_judged(one) == set()
    both = gaps(_bag({MARK: json.dumps(["/head/imu linear_acceleration.x"])}, gyro=False),
                "/seat/imu")
    assert not_scored(both) == {"head_fx", "head_rate"}
    assert not_judged(both) == {"neck_pitch", "head_pitch", "chin_chest", "flexion_hysteresis", "extensor_reflex"}


def test_a_gyro_of_exact_zeros_is_unmeasured_an_accelerometer_only_when_marked():
    m = marked(_bag(gyro=False))
    assert "/head/imu angular_velocity.y" in m
    assert not any("linear_acceleration" in a for a in m)
    assert "/seat/imu linear_acceleration.y" in marked(
        _bag({f"source.{MARK}": json.dumps(["/seat/imu linear_acceleration.y"])}))


@pytest.mark.parametrize("v, s, unit, want", [
    (28.858930282749277, 1.2934, "N·m/rad", "28.9 ± 1.3 N·m/rad"),
    (28563.9, 4321.0, "N/m", "28600 ± 4300 N/m"),
    (0.0499499, 0.00123, "s", "0.0499 ± 0.0012 s"),
    (12.0, 0.096, "", "12.000 ± 0.096"),
    (5.0, None, "m", "5 m"),
    (5.0, 0.0, "m", "5 m"),
])
def test_values_are_rounded_to_two_digits_of_their_sigma(v, s, unit, want):
    assert with_sigma(v, s, unit) == want


def test_explained_below_minus_100_percent_says_worse_than_none():
    assert explained_words(0.982) == "98.2 %"
    assert explained_words(-0.5) == "-50.0 %"
    assert explained_words(-453.87) == ("none: worse than the baseline (residual energy × "
                                        "455)")
