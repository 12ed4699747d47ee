"""Scores in the record's own frames: what a volunteer record measures and the literature rates.

A record of a person (an NBDL sled test, docs/import.md) gives the head's linear acceleration
along sled-fixed axes with gravity removed, its angular acceleration and its rotation from the
initial posture. The package's sensor-frame channels (specific force in the head frame) are not
what those papers rate, so for a record whose head IMU carries its orientation these four are
scored too, by ISO/TS 18571 (``iso18571``), model against measurement:

* ``head_ax_sled``, ``head_az_sled`` (G): R(ψ)·f_head − (0, 1 G), ψ the head's pitch in the
  seat (sled) frame — the measured ψ for the measured head, the model's for the prediction;
* ``head_alpha`` (rad/s²): d/dt of the head's pitch rate;
* ``head_rotation`` (deg): ψ − ψ(first sample), the rotation from the initial posture.

The window is ``WINDOW`` from the record's first sample (its time zero: the NBDL files start
at the test's zero, the head response at ≈ 55–70 ms), not from the onset. No filter is
applied: the rating compares the curves as recorded (the source's own processing), drive
artefacts included (docs/import.md says what they are).
"""

from __future__ import annotations

import numpy as np

from ...model.chain import pitch_of_quaternion, rotate
from ...model.segments import G
from ...topics import HEAD_IMU
from .iso18571 import iso18571

WINDOW = (0.050, 0.250)          # s from the record's first sample
RATE = 1e4                       # Hz, ISO/TS 18571's sampling
CHANNELS = {"head_ax_sled": "G", "head_az_sled": "G", "head_alpha": "rad/s²",
            "head_rotation": "deg"}


def has_orientation(series) -> bool:
    """Whether a head IMU series carries a measured orientation (not the all-zero or identity
    quaternion every sensor-only record holds)."""
    q = series.values.get("quat")
    return q is not None and len(q) > 1 and bool(np.any(np.abs(q[:, 1]) > 1e-9))


def curves(t, fx, fz, pitch, rate) -> dict:
    """The four record-frame curves from a head IMU's specific force (head frame, m/s²), its
    pitch in the seat frame (rad) and pitch rate (rad/s)."""
    sx, sz = rotate(pitch, fx, fz)                   # R(ψ)·f: head frame -> sled axes
    return {"head_ax_sled": sx / G, "head_az_sled": (sz - G) / G,
            "head_alpha": np.gradient(rate, t), "head_rotation": np.degrees(pitch - pitch[0])}


def measured_curves(series) -> dict:
    """The four curves of a measured head IMU series that carries its orientation: its
    specific force, its pitch from the quaternion, its pitch rate (:func:`curves`)."""
    v = series.values
    return curves(series.t, v["lin"][:, 0], v["lin"][:, 2], pitch_of_quaternion(v["quat"]),
                  v["ang"][:, 1])


def resampled(run, measured_topic: str = HEAD_IMU, window=WINDOW):
    """(t s, measured, predicted) of the four curves at ``RATE`` over ``window`` from the
    record's first sample, or None when the record does not measure the head's orientation
    or ends inside the window."""
    m = run.bag.series.get(measured_topic)
    if m is None or not has_orientation(m):
        return None
    meas = measured_curves(m)
    res = run.result
    pred = curves(res.t, res.head_fx, res.head_fz, res.head_pitch, res.head_rate)
    t0 = float(min(m.t[0], res.t[0]))
    tt = t0 + np.arange(window[0], window[1], 1.0 / RATE)
    if tt[-1] > min(m.t[-1], res.t[-1]):
        return None
    return (tt - t0, {k: np.interp(tt, m.t, v) for k, v in meas.items()},
            {k: np.interp(tt, res.t, v) for k, v in pred.items()})


def scores(run, measured_topic: str = HEAD_IMU, window=WINDOW) -> dict | None:
    """ISO/TS 18571 of the model against the record on the four channels (:func:`resampled`),
    or None where that is None."""
    got = resampled(run, measured_topic, window)
    if got is None:
        return None
    _, meas, pred = got
    out = {}
    for name, unit in CHANNELS.items():
        out[name] = {"unit": unit,
                     "iso18571": iso18571(meas[name], pred[name], dt=1.0 / RATE)}
    return {"window_ms": [window[0] * 1e3, window[1] * 1e3],
            "time_zero": "the record's first sample", "filter": "none (as recorded)",
            "channels": out}
