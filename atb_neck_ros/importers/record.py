"""A lab record as the readers hand it over: named channels in source units, on their own
time axes, plus what the record says about test time zero. No conventions applied yet."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import UserError
from ..topics import CHEST_IMU, CHEST_POSITION, HEAD_IMU, HEAD_POSITION, SEAT_IMU

FRAMES = {SEAT_IMU: "seat", CHEST_IMU: "chest", HEAD_IMU: "head",
          HEAD_POSITION: "seat", CHEST_POSITION: "seat"}     # header.frame_id per topic
UNIFORM_JITTER = 0.01    # sample intervals within 1 % of their median count as uniform
MIN_OVERLAP = 0.9        # channels must share this fraction of the longest one's duration


@dataclass
class SourceChannel:
    """One recorded channel: ``t`` record time (s), ``values`` in ``unit`` (as the source
    spells it; '' if the source does not say)."""

    name: str
    t: np.ndarray
    values: np.ndarray
    unit: str = ""

    @property
    def rate_hz(self) -> float:
        return (len(self.t) - 1) / (self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    def describe(self) -> str:
        if len(self.t) < 2:
            return f"{self.name}: {len(self.t)} samples"
        return (f"{self.name}: {len(self.t)} samples at {self.rate_hz:.6g} Hz, "
                f"{self.t[0]:.4f}..{self.t[-1]:.4f} s")


@dataclass
class Record:
    """``time_zero_s``: record time of test time zero (impact) if the record fixes it, with
    ``time_zero_note`` saying how; ``axes``: the axes convention the format implies (None:
    the map must say); ``default_map``: map entries the format itself implies (ISO-MME codes)."""

    source: str
    format: str
    channels: dict
    time_zero_s: float | None = None
    time_zero_note: str = ""
    axes: str | None = None
    default_map: list | None = None
    notes: list = field(default_factory=list)

    def channel(self, name: str) -> SourceChannel:
        if name not in self.channels:
            shown = ", ".join(sorted(self.channels)[:40]) or "none"
            more = f" (+{len(self.channels) - 40} more)" if len(self.channels) > 40 else ""
            raise UserError(f"{self.source}: no channel '{name}' (channels: {shown}{more})")
        return self.channels[name]


def pre_trigger_time_zero(channels) -> tuple[float | None, str]:
    """Record time 0 is test time zero when the record has samples before it (a pre-trigger
    record, the ISO-MME T0 convention); otherwise the record does not say."""
    starts = [float(c.t[0]) for c in channels if len(c.t)]
    if starts and min(starts) < 0.0:
        return 0.0, "record time 0 (the record has pre-trigger samples from " \
                    f"{min(starts):.4f} s)"
    return None, ""


def uniform_axis(name: str, t0: float, dt: float, n: int) -> np.ndarray:
    if not (dt > 0):
        raise UserError(f"{name}: sampling interval {dt!r} s is not positive")
    return t0 + dt * np.arange(n)


def rate_of(ch) -> float:
    """A channel's uniform sample rate (Hz, 6 digits); refuses a non-uniform time axis."""
    dt = np.diff(ch.t)
    if len(dt) < 1 or not np.all(dt > 0):
        raise UserError(f"{ch.name}: time axis is not increasing ({ch.describe()})")
    med = float(np.median(dt))
    if np.max(np.abs(dt - med)) > UNIFORM_JITTER * med:
        raise UserError(f"{ch.name}: non-uniform sampling (intervals {dt.min() * 1e3:.4g}.."
                        f"{dt.max() * 1e3:.4g} ms)")
    return float(f"{1.0 / med:.6g}")


def common_span(record, chans):
    """(start, end) record time all ``chans`` share; refuses channels of incompatible lengths."""
    starts = {n: float(c.t[0]) for n, c in chans.items()}
    ends = {n: float(c.t[-1]) for n, c in chans.items()}
    t0, t1 = max(starts.values()), min(ends.values())
    longest = max(ends[n] - starts[n] for n in chans)
    if t1 - t0 < MIN_OVERLAP * longest:
        found = "; ".join(c.describe() for c in chans.values())
        raise UserError(f"{record.source}: channels of incompatible lengths (they share "
                        f"{max(t1 - t0, 0.0):.4f} s of the longest {longest:.4f} s): {found}")
    return t0, t1


def time_zero_entries(time_zero_s, t_start: float, t_end: float, decisions: list) -> dict:
    """custom_data ``test_time_zero_ns`` if test time zero lies in the common span (else a
    decision saying it does not)."""
    if time_zero_s is not None and t_start <= time_zero_s <= t_end:
        return {"test_time_zero_ns": str(int(round((time_zero_s - t_start) * 1e9)))}
    if time_zero_s is not None:
        decisions.append(f"test time zero {time_zero_s:.4f} s lies outside the common span "
                         f"{t_start:.4f}..{t_end:.4f} s: not recorded")
    return {}
