"""Measured vs predicted channels of a run, on the measured stamps (docs/design.md §3, §4.1).

head_fx, head_fz: head specific force at the head IMU point, head frame (m/s²);
head_rate: head pitch rate (rad/s); head_disp: downward mask displacement from its value at
the time reference (m), when /head/position is present (the mask fiducial sits at
IMU_TO_MASK_TARGET from the head IMU point). The lateral head channel (y) is out of
the planar model's scope and is never scored as a failure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import UserError
from ...model import G
from ...model.chain import mask_target_z
from ...model.segments import IN
from ...topics import HEAD_IMU, HEAD_POSITION
from .unmeasured import gaps, not_scored

UNITS = {"head_fx": "m/s²", "head_fz": "m/s²", "head_rate": "rad/s", "head_disp": "m"}
OUT_OF_SCOPE = {"head_fy": "lateral (out-of-plane) head acceleration: the planar sagittal "
                "model cannot predict it"}
MEASURED_TOPIC = HEAD_IMU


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
    # an axis the record lacks (import wrote 0) or one the missing drive x makes unpredictable
    skip = not_scored(gaps(bag, run.drive_topic)) if topic == MEASURED_TOPIC else set()
    for name, col, series in (("head_fx", 0, "lin"), ("head_fz", 2, "lin"),
                              ("head_rate", 1, "ang")):
        meas = m.values[series][keep, col]
        if name in skip:
            continue
        out[name] = Channel(name, UNITS[name], t, meas, _on(res.t, getattr(res, name), t))
    pos = bag.series.get(HEAD_POSITION)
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


ACF_LAGS = 10                # lags (samples) of the noise's own autocorrelation kept
SETTLE_S = 0.05              # the model's start-up transient excluded from the quiet segment
GUARD_S = 0.02               # quiet ends this long before the drive departs / onset / impact


@dataclass(frozen=True)
class NoiseFloor:
    """The noise a residual is judged against, one channel (docs/design.md §7.2).

    ``sigma`` is the RMS (about its mean) of the residual predicted − measured of the model
    under test in the quiet pre-impact segment; ``dof`` the effective number of independent
    samples behind that estimate; ``acf`` the residual's autocorrelation at lags 1..ACF_LAGS
    there (the noise's own colour: a filtered sensor, or drive noise through a slow mode)."""

    sigma: float
    n: int
    dof: float
    acf: tuple

    @property
    def inflation(self) -> float:
        """n / dof: how many samples one independent sample of this noise is worth."""
        return self.n / self.dof


def quiet_segment(run) -> tuple:
    """(t_start, t_end) s of the quiet segment before impact: the model and the subject at rest.

    It ends GUARD_S before the first of impact (test time zero), onset and the drive's first
    departure from its starting level (mean of 5 samples off the starting median by more than
    max(3 σ_drive, 0.05 G), σ_drive from a robust first-difference scale: ≈ 6.7 σ of that
    mean, so noise alone does not end it). A release into free fall is not quiet: the head
    rings after it, and differently under a wrong model, so its residual is structure, not
    noise. It starts SETTLE_S after the record starts: the model starts at static
    equilibrium under the first (noisy) drive sample, so it rings with that one sample's noise
    for a few time constants of its slow mode (model iii: 1/(ζω) ≈ 45 ms)."""
    t, mag = run.t, np.linalg.norm(run.drive, axis=1)
    t_end = min(run.t_ref, run.result.t_on if run.result.t_on is not None else run.t_ref)
    pre = mag[t < t_end]
    if len(pre) > 10:
        d = np.diff(pre)
        s_drive = 1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(2.0)
        avg = np.convolve(pre, np.ones(5) / 5.0, mode="valid")
        off = np.nonzero(np.abs(avg - np.median(pre[:20])) > max(3.0 * s_drive, 0.05 * G))[0]
        if len(off):
            t_end = min(t_end, float(t[off[0]]))
    return float(t[0]) + SETTLE_S, t_end - GUARD_S


def quiet_samples(t, t0: float, t1: float) -> np.ndarray:
    """Mask of the stamps ``t`` in the quiet segment [t0, t1]; when it holds fewer than 50, all
    that precedes t1 (no settled quiet segment), and at least the first 20 (or 10 %)."""
    sel = (t >= t0) & (t <= t1)
    if sel.sum() < 50:
        sel = t <= t1
    if sel.sum() < 20:
        sel = np.arange(len(t)) < max(20, len(t) // 10)
    return sel


def residual_floor(ch: Channel, t0: float, t1: float) -> NoiseFloor:
    """Noise floor of a channel's residual over the quiet segment [t0, t1] (`floor_of`)."""
    return floor_of(ch.residual[quiet_samples(ch.t, t0, t1)])


def floor_of(q) -> NoiseFloor:
    """Noise floor from a residual ``q`` (predicted − measured) over the quiet segment.

    Why the residual and not the measured channel: what a correct model leaves is the head
    sensor's noise minus the drive sensor's noise carried through the model. In a slip-only
    model head x is the drive's x passed straight through, so a perfect model's head-x
    residual has RMS √(σ_head² + σ_drive²) (√2 σ with equal sensors); head z carries the drive
    noise low-passed by the slip mode, a pitch joint carries it into the pitch rate. Measuring
    it in the quiet segment, under the model being judged, includes every such path without
    modelling the sensors. The variance is taken about the mean (a constant sensor or
    equilibrium offset is not noise), and not from first differences, which would miss the
    low-passed part.

    ``dof`` (Bartlett): Var(s²) ≈ (2σ⁴/n)(1 + 2 Σ ρ_k²) for a Gaussian process, so the
    estimate is worth n / (1 + 2 Σ ρ_k²) white samples; each ρ̂_k² is debiased by its 1/n
    expectation under white noise (summing raw squares would invent colour)."""
    q = np.asarray(q, float)
    c = q - q.mean()
    n = len(c)
    var = float(c @ c) / max(n - 1, 1)
    acf = tuple(float(c[k:] @ c[:-k]) / (var * (n - 1)) if var > 0 else 0.0
                for k in range(1, min(ACF_LAGS, n // 5) + 1))
    excess = sum(max(r * r - 1.0 / n, 0.0) for r in acf)
    return NoiseFloor(max(float(np.sqrt(var)), 1e-9), n, (n - 1) / (1.0 + 2.0 * excess), acf)


def display(name, v):
    """(value, unit) for people: accelerations in G, rates in deg/s, displacements in inches."""
    if UNITS[name] == "m/s²":
        return v / G, "G"
    if UNITS[name] == "rad/s":
        return np.degrees(v), "deg/s"
    return v / IN, "in"
