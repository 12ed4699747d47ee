"""What an unexplained residual looks like (docs/design.md §7.3): when nothing in the library explains it,
tell the user what to add.

For the residual r = measured − predicted left after the best chain of library effects, per
scored channel with significant structure (whitened RMS above the consistency limit):

* ``t_start_ms``, ``t_end_ms``: where 90 % of its excess energy (r²/σ² − 1, above the noise)
  lies (5th to 95th percentile), in ms from the model's onset;
* ``energy_fraction``: the whitened energy inside that window over the whole residual's
  (every scored channel, the fit window);
* two views of an oscillation:

  - ``residual`` view: a damped sinusoid e^(−ζω τ)(a cos ω_d τ + b sin ω_d τ) fitted to the
    residual itself inside the window (variable projection over ω, ζ; a, b linear);
  - ``transfer`` view: an output-error fit of a base-excited 2nd-order filter from predicted to
    measured, measured ≈ H(predicted), y'' + 2ζω(y' − x') + ω²(y − x) = 0 (the filter of
    ``model.measurement.base_excited``) — what identifies a resonance between body and sensor.
    The residual's own spectrum can mislead: behind a 40 Hz, ζ 0.15 mount the residual of a
    50 ms pulse is dominated by the pulse's derivative and peaks near 15 Hz.

  Each view reports its frequency (Hz), damping ratio and the fraction of the residual it
  explains; a view that explains less than half of it is no fit (``null``). The entry's
  ``frequency_hz`` / ``damping_ratio`` are those of the view the hint rests on
  (``hint_rests_on``: the transfer view when it fits, else the residual view, else none);
* ``correlations``: Pearson r of the residual inside the window with the chain's model states
  (slip, slip rate, slip acceleration, head pitch angle and rate, drive z), states that do not
  move (a locked coordinate) left out;
* ``hint``: the above in plain words.

Empty when the residual is consistent with the noise.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ...errors import UserError
from ...model import build, simulate
from ...model.measurement import base_excited, response

EXPLAINS = 0.5            # a view "fits" when it explains most (≥ half) of the residual energy
RESONANT_ZETA = 0.5 ** 0.5  # above 1/√2 a 2nd-order response has no resonant peak: a lag
CORRELATED = 0.6          # |r| from which a residual is said to track a state (r² ≥ 0.36)
F_MIN_HZ = 2.0            # search band of both views (low end: a few cycles in the fit window)
STATE_WORDS = {"slip": "slip", "slip_rate": "slip rate", "slip_acceleration": "slip "
               "acceleration", "pitch": "head pitch", "pitch_rate": "head pitch rate",
               "drive": "the drive"}
CHANNEL_WORDS = {"head_fz": "head z", "head_fx": "head x", "head_rate": "head pitch rate"}


def residual_signature(problem, spec, structured, baseline=None) -> list:
    """Signature entries of the residual of ``spec`` on ``problem`` (best first), [] when no
    channel has significant structure. ``structured``: the channels whose residual fails a
    completeness test of the diagnosis (`completeness.structured_channels`: its variance or
    its colour against what a correct model leaves, docs/design.md §7.2), so
    the signature describes exactly what the verdict found unexplained.

    ``baseline``: the config's own spec. The chain's effects may already mimic part of a
    sensor-side filter (seat_coupling on its bound did, for a 25 Hz mount, leaving a residual no
    filter of the chain's prediction explains), so the transfer view is also fitted from the
    baseline's prediction, and the one explaining more of its own residual is reported, with
    ``"from": "chain" | "baseline"``."""
    structured = set(structured)
    r = simulate_or_none(spec, problem) if structured else None
    if r is None:
        return []
    t_on = r.t_on if r.t_on is not None else problem.t_ref
    states = _states(r, problem)
    r0 = simulate_or_none(baseline, problem) \
        if baseline is not None and baseline != spec else None
    per = []
    for name, tm, meas, sigma in problem.chans:
        pred = np.interp(tm, problem.t, getattr(r, name))
        per.append((name, tm, meas, sigma, pred, (meas - pred) / sigma))
    total = sum(float(w @ w) for *_, w in per)
    out = []
    for name, tm, meas, sigma, pred, w in per:
        if len(w) < 8 or name not in structured:
            continue
        lo, hi = _window(w)
        sel = slice(lo, hi + 1)
        res = meas - pred
        resid = _damped_sine(tm[sel], res[sel])
        transfer = _transfer(problem, r, name, tm, meas, pred, "chain")
        if r0 is not None:
            other = _transfer(problem, r0, name, tm, meas,
                              np.interp(tm, problem.t, getattr(r0, name)), "baseline")
            if other and (not transfer or
                          other["explained_fraction"] > transfer["explained_fraction"]):
                transfer = other
        corr = {}
        for key, series in states.items():
            x = np.interp(tm[sel], problem.t, series)
            if hi - lo > 3 and np.std(x) > 0 and np.std(res[sel]) > 0:
                corr[key] = round(float(np.corrcoef(x, res[sel])[0, 1]), 3)
        entry = {"channel": name,
                 "t_start_ms": round(float((tm[lo] - t_on) * 1e3), 1),
                 "t_end_ms": round(float((tm[hi] - t_on) * 1e3), 1),
                 "energy_fraction": round(float(w[sel] @ w[sel]) / total, 3) if total else 0.0,
                 "frequency_hz": None, "damping_ratio": None, "correlations": corr,
                 "views": {"residual": resid, "transfer": transfer}, "hint_rests_on": None}
        view = "transfer" if transfer else ("residual" if resid else None)
        if view:
            entry.update(frequency_hz=entry["views"][view]["frequency_hz"],
                         damping_ratio=entry["views"][view]["damping_ratio"],
                         hint_rests_on=view)
        entry["hint"] = _hint(entry)
        out.append(entry)
    return sorted(out, key=lambda e: -e["energy_fraction"])


def simulate_or_none(spec, problem):
    """The model of ``spec`` over the problem's drive, None when the model rejects it."""
    try:
        return simulate(build(spec), problem.t, problem.f, pitch_rate=problem.w)
    except (UserError, ValueError, ZeroDivisionError, OverflowError, FloatingPointError):
        return None


def _states(r, problem) -> dict:
    """Model states the residual is correlated with, on the drive stamps."""
    return {"slip": r.slip, "slip_rate": r.slip_rate,
            "slip_acceleration": np.gradient(r.slip_rate, problem.t),
            "pitch": r.head_pitch, "pitch_rate": r.head_rate, "drive": problem.f[:, 2]}


def _lag1(w) -> float:
    c = w - w.mean()
    den = float(c @ c)
    return float(c[1:] @ c[:-1]) / den if den > 0 else 0.0


def _window(w):
    """First and last index holding the 5th..95th percentile of the excess energy."""
    e = np.maximum(w * w - 1.0, 0.0)
    c = np.cumsum(e)
    if c[-1] <= 0:
        return 0, len(w) - 1
    lo = int(np.searchsorted(c, 0.05 * c[-1]))
    hi = int(np.searchsorted(c, 0.95 * c[-1]))
    return lo, min(max(hi, lo + 1), len(w) - 1)


def _f_max(t):
    return 0.45 / float(np.median(np.diff(t)))          # below Nyquist


def _view(f_hz, zeta, explained):
    return {"frequency_hz": round(float(f_hz), 2), "damping_ratio": round(float(zeta), 3),
            "explained_fraction": round(float(explained), 3)}


def fit_mode(cost, f_lo, f_hi, zetas=(0.03, 0.06, 0.1, 0.15, 0.25, 0.4, 0.6, 0.9), n_f=36):
    """Minimise residual vector ``cost(f_hz, zeta)`` over a log-f × ζ grid, then refine."""
    grid = [(f, z) for f in np.geomspace(f_lo, f_hi, n_f) for z in zetas]
    best = min(grid, key=lambda p: float(np.sum(cost(*p) ** 2)))
    lo, hi = (np.log(f_lo), 0.01), (np.log(f_hi), 1.0)
    x0 = np.clip([np.log(best[0]), best[1]], lo, hi)
    sol = least_squares(lambda x: cost(np.exp(x[0]), x[1]), x0, bounds=(lo, hi),
                        diff_step=1e-3, max_nfev=60)
    f, z = float(np.exp(sol.x[0])), float(sol.x[1])
    at_bound = sol.x[0] <= lo[0] + 1e-3 or sol.x[0] >= hi[0] - 1e-3
    return f, z, float(sol.fun @ sol.fun), at_bound


def _damped_sine(t, res):
    """Residual view: a damped sinusoid fitted to the residual (None when it explains < half)."""
    if len(t) < 8:
        return None
    tau = t - t[0]
    e0 = float(res @ res)
    f_lo = max(F_MIN_HZ, 1.0 / max(tau[-1], 1e-3))
    f_hi = _f_max(t)
    if not e0 > 0 or f_lo >= f_hi:
        return None

    def cost(f_hz, zeta):
        w = 2 * np.pi * f_hz
        env = np.exp(-zeta * w * tau)
        wd = w * np.sqrt(max(1.0 - zeta * zeta, 1e-6))
        X = np.c_[env * np.cos(wd * tau), env * np.sin(wd * tau)]
        coef, *_ = np.linalg.lstsq(X, res, rcond=None)
        return X @ coef - res

    f, z, rss, at_bound = fit_mode(cost, f_lo, f_hi)
    explained = 1.0 - rss / e0
    if explained < EXPLAINS or at_bound:
        return None
    return _view(f, z, explained)


def _transfer(problem, r, name, tm, meas, pred, source):
    """Transfer view: output-error fit of measured ≈ H(predicted), H the base-excited 2nd-order
    filter; None when it explains < half of the residual or is not a resonance."""
    e0 = float(np.sum((meas - pred) ** 2))
    start = max(0, int(np.searchsorted(problem.t, tm[0] - 0.05)))   # the sensor at rest here
    t = problem.t[start:]
    x = getattr(r, name)[start:]
    if len(t) < 8 or not e0 > 0:
        return None
    # the drive stamps of a record are uniform (the mean step; jitter of ns is immaterial)
    tu = np.linspace(t[0], t[-1], len(t))

    def cost(f_hz, zeta):
        y = response(*base_excited(2 * np.pi * f_hz, zeta), tu, x)
        return np.interp(tm, tu, y) - meas

    f, z, rss, at_bound = fit_mode(cost, F_MIN_HZ, _f_max(t))
    explained = 1.0 - rss / e0
    if explained < EXPLAINS or at_bound or z > RESONANT_ZETA:
        return None
    return {**_view(f, z, explained), "from": source}


def _hint(e) -> str:
    where = CHANNEL_WORDS.get(e["channel"], e["channel"])
    corr = e["correlations"]
    top = max(corr.items(), key=lambda kv: abs(kv[1])) if corr else None
    if top and abs(top[1]) >= CORRELATED:
        c_words = f"correlated with {STATE_WORDS[top[0]]} (r = {top[1]:+.2f})"
    elif top:
        c_words = f"uncorrelated with the model states (largest |r| {abs(top[1]):.2f}, " \
                  f"{STATE_WORDS[top[0]]})"
    else:
        c_words = "no model state to correlate with"
    head = (f"on {where} from {e['t_start_ms']:.0f} to {e['t_end_ms']:.0f} ms after onset, "
            f"{e['energy_fraction']:.2f} of the residual energy, {c_words}")
    v = e["views"]
    if e["hint_rests_on"] == "transfer":
        tv, rv = v["transfer"], v["residual"]
        other = (f"; the residual's own damped-sine fit says {rv['frequency_hz']:.1f} Hz, "
                 f"ζ {rv['damping_ratio']:.2f} — the transfer view is the one to trust"
                 if rv else "")
        pred = "the prediction" if tv["from"] == "chain" else "the config's own prediction"
        return (f"a {tv['frequency_hz']:.0f} Hz resonance (ζ {tv['damping_ratio']:.2f}) "
                f"between the predicted motion and the sensor {head}: measured ≈ a "
                f"base-excited 2nd-order filter of {pred}, explaining "
                f"{100 * tv['explained_fraction']:.0f} % of its residual (transfer view). A "
                f"resonance the model lacks — e.g. the sensor mount (example plugin "
                f"sensor_mount), a filter between drive and body, or a higher mode{other}")
    if e["hint_rests_on"] == "residual":
        rv = v["residual"]
        return (f"a {rv['frequency_hz']:.0f} Hz damped oscillation (ζ "
                f"{rv['damping_ratio']:.2f}) {head}, fitted to the residual itself (residual "
                f"view; no filter from predicted to measured explains it): an oscillation the "
                f"model lacks that does not follow from its own motion — e.g. a loose part "
                f"ringing, or a mode driven from elsewhere")
    if top and abs(top[1]) >= CORRELATED:
        return (f"a transient {head}: a term depending on {STATE_WORDS[top[0]]} the model "
                f"lacks (no oscillation fits)")
    return f"a transient {head}; neither an oscillation nor a model state explains it"
