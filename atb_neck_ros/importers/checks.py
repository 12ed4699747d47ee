"""Consistency checks of a kinematic record against its declarations (they can fail).

* **angle**: a segment's declared angle against the double integral (from rest) of its
  declared angular acceleration, max |difference| over the record, deg;
* **relative displacement**, x and z: a segment's displacement relative to the drive segment
  (its own minus the drive's when both are declared relative to the sled; as declared when it
  is relative to the drive) against the double integral of the difference of their inertial
  accelerations in fixed axes (gravity removed: the sled's own acceleration cancels), mm.

Both integrate accelerations after an SAE J211-1 CFC 180 filter, the class J211 gives for
accelerations integrated to velocity or displacement; it keeps short contact spikes (a T1
z channel's ≈ 100 G over a few ms) from counting at full amplitude while leaving the
integral's low-frequency content unchanged (a zero-phase filter of unit DC gain). The
topics keep the unfiltered values.

The limit, not fitted to any record, adds three error budgets a correct declaration can
still show:

* offset: an acceleration offset b integrates to b·T²/2 over T. b is bounded from the record
  itself: |mean| + 3 standard errors of the integrand over its quiet samples (before any
  declared acceleration first exceeds 1 G, the part of a sled record before the pulse).
* gain: SAE J211-1 lets a data channel's amplitude response lie between +0.5 and −1 dB in its
  passband, so two channels of one quantity may disagree by 1 − 10^(−1/20) = 10.9 % of the
  quantity's peak.
* integration rule: the record's own integrated channels may come from another rule; the
  max |trapezoid − rectangle| double integral bounds that.
"""

from __future__ import annotations

import numpy as np

from ..analysis.evaluation.filters import cfc_filter
from .conventions import cumtrapz

CFC_INTEGRATE = 180.0
GAIN_TOLERANCE = 1.0 - 10.0 ** (-1.0 / 20.0)
QUIET_G = 1.0
MIN_QUIET = 10
COVERAGE = 3.0                     # standard errors of the offset estimate


def double_integral(a, dt: float, rule: str = "trapezoid") -> np.ndarray:
    a = np.asarray(a, float)
    if rule == "rectangle":
        v = np.concatenate([[0.0], np.cumsum(a[:-1]) * dt])
        return np.concatenate([[0.0], np.cumsum(v[:-1]) * dt])
    return cumtrapz(cumtrapz(a, dt), dt)


def quiet_samples(accelerations, g: float) -> int:
    """Samples before any acceleration (m/s²) first exceeds QUIET_G (at least MIN_QUIET)."""
    big = np.any(np.abs(np.asarray(accelerations)) > QUIET_G * g, axis=0)
    first = int(np.argmax(big)) if big.any() else big.size
    return max(first, MIN_QUIET)


def offset_bound(x, quiet: int) -> float:
    """|mean| + COVERAGE standard errors over the quiet samples (the first is skipped: a
    record that starts at exactly 0 by construction)."""
    q = np.asarray(x[1:quiet], float)
    return float(abs(q.mean()) + COVERAGE * q.std(ddof=1) / np.sqrt(q.size))


def integration_check(name, acc, target, t, quiet: int, scale: float, unit: str) -> dict:
    """max |∬ CFC-filtered ``acc`` − ``target``| against the budget of the module docstring;
    ``scale`` turns SI (m, rad) into the reported ``unit``."""
    dt = float(t[1] - t[0])
    a = cfc_filter(acc, t, CFC_INTEGRATE)
    integral = double_integral(a, dt)
    value = float(np.max(np.abs(integral - target)))
    T = float(t[-1] - t[0])
    offset = offset_bound(a, quiet) * T * T / 2.0
    gain = GAIN_TOLERANCE * float(np.max(np.abs(target)))
    rule = float(np.max(np.abs(integral - double_integral(a, dt, "rectangle"))))
    limit = offset + gain + rule
    return {"name": name, "value": round(value * scale, 4), "limit": round(limit * scale, 4),
            "passed": bool(value <= limit), "unit": unit,
            "budget": f"offset {offset * scale:.2f} + gain {gain * scale:.2f} + rule "
                      f"{rule * scale:.2f} {unit}"}


def run(segs: dict, drive: str, t: np.ndarray, g: float) -> tuple[list, list]:
    """The checks a record's declarations allow, and notes on those it does not."""
    accs = [s["f_fixed"][:, k] - (g if k == 2 else 0.0) for s in segs.values()
            for k, a in enumerate("xyz") if a in s["accs"]]
    quiet = quiet_samples(accs, g) if accs else MIN_QUIET
    checks, notes = [], []
    for topic, s in segs.items():
        if s["angle"] is not None and s["alpha"] is not None:
            checks.append(integration_check(
                f"{topic} angle vs double integral of angular acceleration (from rest)",
                s["alpha"]["grid"], s["theta"], t, quiet, 180.0 / np.pi, "deg"))
    for topic, s in segs.items():
        if topic == drive or not s["disp"]:
            continue
        for k, axis in ((0, "x"), (2, "z")):
            c = _relative(topic, s, segs[drive], drive, axis, k, t, quiet, g)
            (checks if isinstance(c, dict) else notes).append(c)
    return checks, notes


def _relative(topic, s, d, drive, axis, k, t, quiet, g):
    if axis not in s["disp"]:
        return f"{topic} {axis} displacement not declared: no relative-displacement check"
    disp, ref = s["disp"][axis]
    if ref == "sled":
        if axis not in d["disp"] or d["disp"][axis][1] != "sled":
            return (f"{topic} {axis} displacement is relative to the sled but {drive} has no "
                    f"{axis} displacement relative to the sled: no relative-displacement check")
        disp = disp - d["disp"][axis][0]
    elif ref != drive:
        return f"{topic} {axis} displacement is relative to {ref}: no check against {drive}"
    if axis not in s["accs"] or axis not in d["accs"]:
        return f"{topic} or {drive} has no {axis} acceleration: no relative-displacement check"
    rel_acc = s["f_fixed"][:, k] - d["f_fixed"][:, k]     # gravity cancels in the difference
    return integration_check(
        f"{topic} {axis} displacement relative to {drive} vs double integral of relative "
        f"acceleration", rel_acc, disp, t, quiet, 1e3, "mm")


def line(c: dict) -> str:
    """One printed line: name, value, limit, pass/FAIL, units and the limit's budget."""
    return (f"check {c['name']}: {c['value']:.2f} {c['unit']}, limit {c['limit']:.2f} "
            f"{c['unit']} ({c['budget']}): {'pass' if c['passed'] else 'FAIL'}")
