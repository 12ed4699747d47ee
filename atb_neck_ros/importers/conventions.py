"""Lab conventions → the bag's conventions (docs/design.md §2): axes, units, gravity, one sample rate.

Axes. SAE J211-1 and ISO-MME (ISO/TS 13499) use a right-handed frame with x forward, y to the
right, z **down**; REP-103 and docs/design.md §2 use x forward, y left, z up. The second is the first
rotated 180° about x, so every vector — acceleration, angular velocity, displacement — keeps
x and changes the sign of y and z (:func:`j211_to_rep103`).

Gravity. A crash record's accelerations usually have the static offset removed (an
accelerometer at rest reads 0, in free fall −1 G upward); our IMUs report specific force
(REP-145: +1 G up at rest, 0 in free fall). :func:`decide_gravity` reads the levels the
vertical channels sit at before impact and :func:`gravity_in_frame` is what to add back.

Rate. Channels recorded at different rates are brought to one uniform rate with
:func:`scipy.signal.resample_poly` (a polyphase FIR, anti-aliased when it decimates).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import UserError
from ..model import G
from ..model.segments import IN

AXES = ("sae_j211", "rep103")

# unit spelling (lower case, spaces removed) -> (quantity, factor to SI)
_UNITS = {
    "acceleration": (("g", "g0", "gn", "gs"), G),
    "acceleration_si": (("m/s²", "m/s^2", "m/s**2", "m/s2", "m/(s*s)", "m/(s^2)", "ms-2",
                         "m*s^-2"), 1.0),
    "angular_velocity": (("rad/s", "rad/sec", "rad*s^-1", "1/s"), 1.0),
    "angular_velocity_deg": (("deg/s", "°/s", "deg/sec", "degree/s", "degrees/s", "dps"),
                             np.pi / 180.0),
    "length_mm": (("mm", "millimetre", "millimeter"), 1e-3),
    "length_m": (("m", "metre", "meter"), 1.0),
    "length_cm": (("cm",), 1e-2),
    "length_in": (("in", "inch", "inches", '"'), IN),
}
_QUANTITY = {"acceleration": "linear_acceleration", "acceleration_si": "linear_acceleration",
             "angular_velocity": "angular_velocity", "angular_velocity_deg": "angular_velocity",
             "length_mm": "point", "length_m": "point", "length_cm": "point",
             "length_in": "point"}
SI_UNIT = {"linear_acceleration": "m/s²", "angular_velocity": "rad/s", "point": "m"}


def to_si(values, unit: str, field: str, channel: str) -> np.ndarray:
    """Values in ``unit`` → SI for a message ``field`` (linear_acceleration, angular_velocity,
    point). Refuses a unit it does not know or one of the wrong kind, naming the channel."""
    u = re.sub(r"\s+", "", str(unit or "")).lower()
    for kind, (names, factor) in _UNITS.items():
        if u in names:
            if _QUANTITY[kind] != field:
                raise UserError(f"{channel}: unit '{unit}' is not a unit of {field} "
                                f"(expected e.g. {SI_UNIT[field]})")
            return np.asarray(values, float) * factor
    known = ", ".join(n[0] for k, (n, _) in _UNITS.items() if _QUANTITY[k] == field)
    raise UserError(f"{channel}: unknown unit '{unit}' for {field} (known: {known})")


def j211_to_rep103(axis: str, values):
    """One axis of an SAE J211 / ISO-MME vector (x fwd, y right, z down) in REP-103 (x fwd,
    y left, z up): a rotation of 180° about x keeps x and negates y and z."""
    return np.asarray(values, float) * (1.0 if axis == "x" else -1.0)


# --- gravity --------------------------------------------------------------------------------

@dataclass(frozen=True)
class GravityDecision:
    """``source``: 'included' (the record is specific force) or 'removed' (kinematic
    acceleration, static offset taken out); ``reason``: one sentence with the levels seen."""
    source: str
    reason: str
    levels_g: dict


LEVEL_TOL_G = 0.3          # a pre-impact level is "at" −1, 0 or +1 G within this
MIN_LEVEL_FRACTION = 0.05  # of the pre-impact samples, for a level to count


def pre_impact_levels(z_g: np.ndarray) -> dict:
    """Fractions of pre-impact samples (z in G, z up) near −1, 0 and +1 G, their mean and
    count (no samples: fractions 0, mean None — a record that starts at its impact)."""
    z = np.asarray(z_g, float)
    if not z.size:
        return {"-1G": 0.0, "+0G": 0.0, "+1G": 0.0, "mean": None, "n": 0}
    out = {f"{lvl:+d}G": float(np.mean(np.abs(z - lvl) < LEVEL_TOL_G)) for lvl in (-1, 0, 1)}
    out.update(mean=float(np.mean(z)), n=int(z.size))
    return out


def _levels_words(name, v) -> str:
    if not v["n"]:
        return f"{name}: no pre-impact samples"
    return (f"{name}: mean {v['mean']:+.2f} G, at -1 G {100 * v['-1G']:.0f} %, "
            f"0 G {100 * v['+0G']:.0f} %, +1 G {100 * v['+1G']:.0f} %")


def decide_gravity(vertical: dict, mode: str = "auto") -> GravityDecision:
    """Whether the record's accelerations include gravity.

    ``vertical``: channel name -> pre-impact z samples in G (z up, a non-rotating body: seat
    or chest). With gravity included a drop reads +1 G seated and 0 in free fall; with it
    removed, 0 seated and −1 G in free fall. So: any level at −1 G → removed; at +1 G →
    included; only ≈ 0 → removed (at rest with the static offset taken out, the crash-lab
    default — a record that starts in free fall with gravity included reads the same: pass
    ``--gravity included``). ``mode`` 'included' / 'removed' forces the answer.
    """
    levels = {name: pre_impact_levels(z) for name, z in vertical.items()}
    shown = "; ".join(_levels_words(n, v) for n, v in levels.items())
    if mode in ("included", "removed"):
        return GravityDecision(mode, f"forced by --gravity {mode} (pre-impact {shown})", levels)
    if mode != "auto":
        raise UserError(f"--gravity {mode}: expected auto, included or removed")
    if not levels:
        raise UserError("--gravity auto needs a vertical seat or chest acceleration channel; "
                        "pass --gravity included or removed")
    minus = max(v["-1G"] for v in levels.values())
    plus = max(v["+1G"] for v in levels.values())
    zero = max(v["+0G"] for v in levels.values())
    if minus >= MIN_LEVEL_FRACTION and minus > plus:
        return GravityDecision("removed", f"pre-impact level at -1 G (free fall with the "
                               f"static offset removed): {shown}", levels)
    if plus >= MIN_LEVEL_FRACTION:
        return GravityDecision("included", f"pre-impact level at +1 G (at rest, specific "
                               f"force): {shown}", levels)
    if zero >= 1.0 - MIN_LEVEL_FRACTION:
        return GravityDecision("removed", f"pre-impact ≈ 0 G, taken as at rest with the static "
                               f"offset removed (a record starting in free fall with gravity "
                               f"included reads the same: then pass --gravity included): "
                               f"{shown}", levels)
    raise UserError(f"cannot decide gravity from the pre-impact levels ({shown}); pass "
                    f"--gravity included or removed")


def gravity_in_frame(pitch_rad) -> np.ndarray:
    """Specific force of gravity (1 G up, m/s²) in a frame pitched by φ about +y from the
    upright seat frame: R(−φ)·(0, 0, g) = (−g sin φ, 0, g cos φ) (docs/design.md §4 rotation)."""
    phi = np.asarray(pitch_rad, float)
    return np.stack([-G * np.sin(phi), np.zeros_like(phi), G * np.cos(phi)], axis=-1)


def cumtrapz(y, dt: float) -> np.ndarray:
    """Cumulative trapezoid integral of uniformly sampled ``y``, 0 at the first sample (from
    rest)."""
    y = np.asarray(y, float)
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)])


# --- rate -----------------------------------------------------------------------------------

def resample_uniform(t0: float, rate_in: float, x: np.ndarray, rate_out: float):
    """(t, x) of a uniformly sampled channel brought to ``rate_out`` Hz with
    ``scipy.signal.resample_poly`` (its Kaiser FIR anti-aliases a decimation). The ratio is
    a fraction close to ``rate_out / rate_in`` (denominator ≤ 1000)."""
    from scipy.signal import resample_poly
    x = np.asarray(x, float)
    if abs(rate_in - rate_out) <= 1e-9 * rate_out:
        return t0 + np.arange(len(x)) / rate_in, x
    frac = Fraction(rate_out / rate_in).limit_denominator(1000)
    # padtype='line' keeps a channel's end levels (a 1 G offset) from ringing down to zero
    y = resample_poly(x, frac.numerator, frac.denominator, padtype="line")
    rate = rate_in * frac.numerator / frac.denominator
    return t0 + np.arange(len(y)) / rate, y
