"""Scores in the record's own frames (analysis/evaluation/record_frame.py), against hand-made
records."""

import numpy as np

from atb_neck_ros.analysis.evaluation import record_frame
from atb_neck_ros.analysis.identification.diagnosis import completeness_answer
from atb_neck_ros.model.chain import pitch_of_quaternion
from atb_neck_ros.model.segments import G


def test_curves_turn_the_head_frame_reading_back_into_the_sled_axes():
    """A head pitched by ψ(t) whose CG accelerates by a(t) along the sled axes reads the
    specific force R(−ψ)·(a + (0, g)) in its own frame; the curves give a back in G."""
    t = np.linspace(0.0, 0.3, 601)
    psi = np.radians(80.0) * np.sin(np.pi * t / 0.3) ** 2
    ax, az = -20 * G * np.sin(np.pi * t / 0.3), 5 * G * np.sin(2 * np.pi * t / 0.3)
    fx_s, fz_s = ax, az + G
    fx = fx_s * np.cos(psi) - fz_s * np.sin(psi)          # R(−ψ), written out
    fz = fx_s * np.sin(psi) + fz_s * np.cos(psi)
    rate = np.gradient(psi, t)
    c = record_frame.curves(t, fx, fz, psi, rate)
    assert np.allclose(c["head_ax_sled"], ax / G, atol=1e-12)
    assert np.allclose(c["head_az_sled"], az / G, atol=1e-12)
    assert np.allclose(c["head_rotation"], np.degrees(psi - psi[0]), atol=1e-12)
    assert np.allclose(c["head_alpha"], np.gradient(rate, t))


def test_pitch_of_a_quaternion_about_y():
    psi = np.array([0.0, 0.3, -0.2, 1.5])
    q = np.column_stack([np.zeros(4), np.sin(psi / 2), np.zeros(4), np.cos(psi / 2)])
    assert np.allclose(pitch_of_quaternion(q), psi)


def test_completeness_is_answered_apart_from_the_named_effect():
    st = {"head_fz": {"rms_over_noise": 136.5, "consistent": False},
          "head_fx": {"rms_over_noise": 0.98, "consistent": True}}
    v = {"missing_effect": "helmet_mass", "confidence": "ambiguous",
         "completeness": {"chain": ["helmet_mass"], "by_channel": st, "consistent": False}}
    done, why = completeness_answer(v)
    assert done is False and "head_fz 136× floor" in why and "head_fx" not in why
    v["completeness"]["consistent"] = True
    assert completeness_answer(v)[0] is True


def test_pitch_quaternion_scalar_and_array_agree_and_invert():
    from atb_neck_ros.model.chain import pitch_quaternion
    psi = np.array([0.0, 0.3, -0.2, 1.5, -3.0])
    arrays = np.stack(np.broadcast_arrays(*pitch_quaternion(psi)), axis=-1)
    scalars = np.array([pitch_quaternion(float(p)) for p in psi])
    assert np.array_equal(arrays, scalars) and np.allclose(np.linalg.norm(arrays, axis=1), 1)
    assert np.allclose(pitch_of_quaternion(arrays), psi)
