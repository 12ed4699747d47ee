"""Explanations outside the library that a named effect must beat (docs/design.md §6, §8.4).

`high` says the record is explained by *this* library effect and by nothing else considered.
The library's rivals are each other (the runner-up gap); a weak residual near the noise floor
has rivals outside it too, and the commonest in a lab are on the sensor side: the head IMU on a
resonant bracket or bite block (held-out bags: a 64 Hz mount with a baseline residual 1.26× the
floor was named `active_muscle`, `high` — a 2.7 kN/m, 35 ms muscle explaining 34 % of it and
leaving a residual the completeness test cannot tell from noise), and a clock offset between
the drive and head sensors. Both are fitted here to the config's own prediction, with no
library effect added, and scored like a candidate (BIC on the same whitened residual):

- ``sensor mount``: measured = H(predicted) on the head accelerometer channels, H the
  base-excited second-order filter of docs/design.md §8.2 (`model.measurement.base_excited`), ω over the
  example plugin's range, ζ 0.01–1; 2 parameters;
- ``clock offset``: every head channel read δ late, |δ| ≤ CLOCK_S; 1 parameter;
- ``DAQ filter``: every head channel read through a Butterworth low-pass — causal of order
  2 or 4 (a data-acquisition chain's anti-alias and conditioning filters), or phaseless,
  order 2 forward and back (the post-processing of SAE J211-1's channel frequency classes)
  — the corner fc from DAQ_HZ up; 2 parameters (fc and the variant chosen). Unlike the
  mount it also filters the pitch rate.

The verdict (`verdict.separation_failures`) requires the named effect to beat each by the
contract's separation (ΔBIC ≥ 10, the likelihood part scaled by the named effect's noise
scale c: the noise's, or the misfit's when the record is not complete, `verdict.scales`). They
are never named: they are not effects of the model, and the residual signature (docs/design.md §7.3)
already describes what they would be.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import butter, filtfilt, lfilter, lfilter_zi

from ...model.measurement import base_excited, response
from .fitting import bic
from .signature import fit_mode, simulate_or_none

MOUNT_HZ = (60.0 / (2 * np.pi), 1500.0 / (2 * np.pi))   # the example plugin's ω range
ACCEL = ("head_fx", "head_fz")
CLOCK_S = 0.010              # ±10 ms: lab offsets are a few ms; beyond that a sync failure
DAQ_HZ = 20.0                # lowest corner: a fifth of the lowest SAE J211-1 class's (CFC 60,
                             # 100 Hz); a slower filter would remove the impact it records
DAQ_VARIANTS = (("causal", 2), ("causal", 4), ("phaseless", 2))


def measurement_alternatives(problem, spec) -> list:
    """[{"label", "params", "rss", "k", "bic"}] of the rivals above on ``problem`` under the
    config's ``spec``; [] when the model rejects the record."""
    r = simulate_or_none(spec, problem)
    if r is None:
        return []
    n = problem.n
    chans = [(name, tm, meas, sigma, getattr(r, name)) for name, tm, meas, sigma in problem.chans]
    start = max(0, int(np.searchsorted(problem.t, min(c[1][0] for c in chans) - 0.05)))
    t = problem.t[start:]
    tu = np.linspace(t[0], t[-1], len(t))      # the filter's uniform grid
    out = []
    # what the mount does not change, once: the accelerometers' prediction on the filter's
    # grid, and the other channels' whitened residual
    on_grid = {name: np.interp(tu, t, x[start:]) for name, *_, x in chans if name in ACCEL}
    fixed = {name: (np.interp(tm, t, x[start:]) - meas) / sigma
             for name, tm, meas, sigma, x in chans if name not in ACCEL}

    def mount(f_hz, zeta):
        abc = base_excited(2 * np.pi * f_hz, zeta)
        return np.concatenate([
            (np.interp(tm, tu, response(*abc, tu, on_grid[name])) - meas) / sigma
            if name in ACCEL else fixed[name] for name, tm, meas, sigma, _ in chans])
    if any(c[0] in ACCEL for c in chans) and len(t) > 8:
        # a coarse grid (the mount band is 3.2 octaves: 8 % steps), refined by least squares
        f, z, rss, _ = fit_mode(mount, *MOUNT_HZ, zetas=(0.05, 0.15, 0.3, 0.5, 0.8), n_f=16)
        out.append({"label": f"a {f:.0f} Hz, ζ {z:.2f} head-sensor mount",
                    "params": {"frequency_hz": f, "damping_ratio": z}, "rss": rss, "k": 2})

    if len(t) > 8:
        out += daq_filters(chans, start, t, tu)

    def clock(delta):
        return float(sum(np.sum(((np.interp(tm - delta, problem.t, x) - meas) / sigma) ** 2)
                         for _, tm, meas, sigma, x in chans))
    grid = np.linspace(-CLOCK_S, CLOCK_S, 41)
    d0 = grid[int(np.argmin([clock(d) for d in grid]))]
    step = grid[1] - grid[0]
    sol = minimize_scalar(clock, bounds=(max(d0 - step, -CLOCK_S), min(d0 + step, CLOCK_S)),
                          method="bounded", options={"xatol": 1e-6})
    out.append({"label": f"a {sol.x * 1e3:+.1f} ms clock offset of the head sensors "
                         "(stamps ahead of the drive's)",
                "params": {"offset_s": float(sol.x)}, "rss": float(sol.fun), "k": 1})
    for a in out:
        a["bic"] = float(bic(a["rss"], n, a["k"]))
    return out


def lowpass(x, fc_hz, variant, fs_hz):
    """``x`` through a digital Butterworth low-pass (bilinear, `scipy.signal.butter`) of
    ``variant`` = (kind, order): causal, started in its steady state for the first sample (a
    filter that has long seen it), or phaseless (`filtfilt`, the order applied both ways).
    ``x`` may hold many signals, one a row: each is filtered alone (along the last axis)."""
    kind, order = variant
    b, a = butter(order, min(fc_hz / (fs_hz / 2), 0.99))
    if kind == "phaseless":
        return filtfilt(b, a, x, axis=-1)
    x = np.asarray(x)
    return lfilter(b, a, x, axis=-1, zi=lfilter_zi(b, a) * x[..., :1])[0]


def daq_filters(chans, start, t, tu) -> list:
    """The DAQ-filter rival (module docstring), the best of DAQ_VARIANTS: the corner by a
    log grid over DAQ_HZ … 0.45 fs (10 % steps), refined by bounded search between the grid
    points beside the best."""
    fs = (len(tu) - 1) / (tu[-1] - tu[0])
    hi = 0.45 * fs
    if hi <= DAQ_HZ:
        return []
    on_grid = [(tm, meas, sigma) for _, tm, meas, sigma, _ in chans]
    rows = np.vstack([np.interp(tu, t, x[start:]) for *_, x in chans])   # filtered at once

    def rss(fc, variant):
        y = lowpass(rows, fc, variant, fs)
        return float(sum(np.sum(((np.interp(tm, tu, yk) - meas) / sigma) ** 2)
                         for (tm, meas, sigma), yk in zip(on_grid, y)))
    grid = np.geomspace(DAQ_HZ, hi, 1 + int(np.ceil(np.log(hi / DAQ_HZ) / np.log(1.10))))
    best = None
    for variant in DAQ_VARIANTS:
        i = int(np.argmin([rss(f, variant) for f in grid]))
        lo_, hi_ = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        sol = minimize_scalar(lambda lf: rss(np.exp(lf), variant), method="bounded",
                              bounds=(np.log(lo_), np.log(hi_)), options={"xatol": 1e-4})
        if best is None or sol.fun < best[2]:
            best = (float(np.exp(sol.x)), variant, float(sol.fun))
    fc, (kind, order), r = best
    return [{"label": f"a {fc:.0f} Hz order-{order} {kind} low-pass of the head channels "
                      "(a DAQ filter)", "params": {"corner_hz": fc, "kind": kind, "order": order},
             "rss": r, "k": 2}]
