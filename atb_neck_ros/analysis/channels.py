"""Measured vs predicted channels of a run, on the measured stamps (SPEC §3, §4.1).

head_fx, head_fz: head specific force at the head IMU point, head frame (m/s²);
head_rate: head pitch rate (rad/s); head_disp: downward mask displacement from its value at
the time reference (m), when /head/position is present (the mask fiducial sits at
IMU_TO_MASK_TARGET from the head IMU point). The lateral head channel (y) is out of
the planar model's scope and is never scored as a failure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..model import G
from ..model.chain import mask_target_z

UNITS = {"head_fx": "m/s²", "head_fz": "m/s²", "head_rate": "rad/s", "head_disp": "m"}
OUT_OF_SCOPE = {"head_fy": "lateral (out-of-plane) head acceleration: the planar sagittal "
                "model cannot predict it"}
MEASURED_TOPIC = "/head/imu"


@dataclass
class Channel:
    name: str
    unit: str
    t: np.ndarray            # s (bag stamps)
    measured: np.ndarray
    predicted: np.ndarray

    @property
    def residual(self):
        return self.predicted - self.measured


def _on(t_src, y_src, t):
    return np.interp(t, t_src, y_src)


def channels(run, topic: str = MEASURED_TOPIC) -> dict:
    """Channels a run can be compared on; UserError naming the missing measured topic."""
    bag, res = run.bag, run.result
    if topic not in bag.series:
        raise UserError(f"{bag.path}: measured topic {topic} not in the bag (topics present: "
                        f"{', '.join(sorted(bag.topics))})")
    m = bag.series[topic]
    lo, hi = res.t[0], res.t[-1]
    keep = (m.t >= lo) & (m.t <= hi)
    t = m.t[keep]
    out = {}
    for name, col, series in (("head_fx", 0, "lin"), ("head_fz", 2, "lin"),
                              ("head_rate", 1, "ang")):
        meas = m.values[series][keep, col]
        if name == "head_rate" and not np.any(np.abs(meas) > 0):
            continue                                   # no gyro in this record
        out[name] = Channel(name, UNITS[name], t, meas, _on(res.t, getattr(res, name), t))
    pos = bag.series.get("/head/position")
    if pos is not None and len(pos) > 3:
        keep_p = (pos.t >= lo) & (pos.t <= hi)
        tp, z = pos.t[keep_p], pos.values["point"][keep_p, 2]
        meas = np.interp(run.t_ref, tp, z) - z
        pz = mask_target_z(res.head_dz, res.head_pitch) + res.torso_dz
        pred_full = np.interp(run.t_ref, res.t, pz) - pz
        out["head_disp"] = Channel("head_disp", "m", tp, meas, _on(res.t, pred_full, tp))
    return out


def noise_sigma(ch: Channel, t_ref: float, t_on: float | None) -> float:
    """Measurement noise of a channel from the quiet segment before impact/onset: the RMS of
    first differences / √2 (white noise; insensitive to slow trends)."""
    end = min(t_ref, t_on if t_on is not None else t_ref) - 0.02
    q = ch.measured[ch.t < end]
    if len(q) < 20:
        q = ch.measured[: max(20, len(ch.measured) // 10)]
    d = np.diff(q)
    # drop the release transient (a few large steps) with a robust scale
    mad = np.median(np.abs(d - np.median(d))) * 1.4826
    if mad > 0:
        d = d[np.abs(d) < 6 * mad]
    s = float(np.sqrt(np.mean(d * d) / 2.0)) if len(d) else 0.0
    return max(s, 1e-9)


def display(name, v):
    """(value, unit) for people: accelerations in G, rates in deg/s, displacements in inches."""
    if UNITS[name] == "m/s²":
        return v / G, "G"
    if UNITS[name] == "rad/s":
        return np.degrees(v), "deg/s"
    return v / 0.0254, "in"
