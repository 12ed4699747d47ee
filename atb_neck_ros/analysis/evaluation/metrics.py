"""Model-vs-test metrics: RMS, peak and timing errors, Sprague & Geers, ISO/TS 18571, and
failure windows (where the residual leaves the noise floor)."""

from __future__ import annotations

import numpy as np

from .channels import Channel
from .filters import cfc_filter
from .iso18571 import iso18571


def sprague_geers(measured, computed) -> dict:
    """Sprague & Geers (2004) magnitude M, phase P and combined C error factors."""
    m, c = np.asarray(measured, float), np.asarray(computed, float)
    mm, cc, mc = (m * m).sum(), (c * c).sum(), (m * c).sum()
    if mm == 0 or cc == 0:                     # a curve that is identically zero has no phase
        return {"M": float(np.sqrt(cc / mm) - 1.0) if mm else None, "P": None, "C": None}
    M = np.sqrt(cc / mm) - 1.0
    P = np.arccos(np.clip(mc / np.sqrt(mm * cc), -1.0, 1.0)) / np.pi
    return {"M": float(M), "P": float(P), "C": float(np.hypot(M, P))}


def resample(t, y, dt):
    tt = np.arange(t[0], t[-1] + 0.5 * dt, dt)
    return tt, np.interp(tt, t, y)


def channel_metrics(ch: Channel, t_ref: float, window=(0.0, 0.3), cfc=60.0,
                    iso_dt: float = 1e-4) -> dict:
    """Metrics of one channel over [t_ref + window[0], t_ref + window[1]] after CFC filtering
    of both curves (None: unfiltered). ISO/TS 18571 on curves resampled to 10 kHz."""
    meas = cfc_filter(ch.measured, ch.t, cfc)
    pred = cfc_filter(ch.predicted, ch.t, cfc)
    sel = (ch.t >= t_ref + window[0]) & (ch.t <= t_ref + window[1])
    t, m, p = ch.t[sel], meas[sel], pred[sel]
    if len(t) < 10:
        return {"error": "window holds fewer than 10 samples"}
    km, kp = int(np.argmax(m)), int(np.argmax(p))
    if abs(m.min()) > abs(m.max()):                  # a negative-going channel: its extreme
        km, kp = int(np.argmin(m)), int(np.argmin(p))
    tt, mr = resample(t, m, iso_dt)
    _, pr = resample(t, p, iso_dt)
    # a prediction that is 0 throughout (a locked joint's rate) has no peak to time
    flat = not np.any(np.abs(p) > 1e-12 * max(float(np.abs(m).max()), 1e-300))
    out = {
        "unit": ch.unit,
        "rms": float(np.sqrt(np.mean((p - m) ** 2))),
        "peak_measured": float(m[km]), "peak_predicted": float(p[kp]),
        "peak_error": float(p[kp] - m[km]),
        "peak_error_pct": float(100.0 * (p[kp] - m[km]) / m[km]) if m[km] else None,
        "t_peak_measured_ms": float((t[km] - t_ref) * 1e3),
        "t_peak_predicted_ms": None if flat else float((t[kp] - t_ref) * 1e3),
        "peak_time_error_ms": None if flat else float((t[kp] - t[km]) * 1e3),
        "sprague_geers": sprague_geers(m, p),
        "iso18571": iso18571(mr, pr, dt=iso_dt),
    }
    return out


def failure_windows(ch: Channel, sigma: float, t_ref: float, k: float = 3.0,
                    min_ms: float = 5.0, merge_ms: float = 5.0, cfc=60.0) -> list:
    """Spans (ms from t_ref) where the |residual| exceeds k × the noise floor, ranked by
    residual energy. The residual is CFC-filtered first so single noisy samples do not count;
    the floor is k·σ of the filtered noise (σ scaled by the filter's noise bandwidth)."""
    r = cfc_filter(ch.residual, ch.t, cfc)
    dt = float(np.median(np.diff(ch.t)))
    # white noise through the filter: variance scales with bandwidth ≈ 2.0775·CFC·1.1 / (fs/2)
    bw = min(1.0, (2.0775 * cfc * 1.11) / (0.5 / dt)) if cfc else 1.0
    floor = k * sigma * np.sqrt(2.0 * bw)     # residual = model − measured: measured noise only
    above = np.abs(r) > floor
    spans, i, n = [], 0, len(r)
    while i < n:
        if above[i]:
            j = i
            while j + 1 < n and above[j + 1]:
                j += 1
            spans.append([i, j])
            i = j + 1
        else:
            i += 1
    merged = []
    for s in spans:
        if merged and (ch.t[s[0]] - ch.t[merged[-1][1]]) * 1e3 <= merge_ms:
            merged[-1][1] = s[1]
        else:
            merged.append(s)
    out = []
    for a, b in merged:
        if (ch.t[b] - ch.t[a]) * 1e3 + dt * 1e3 < min_ms:
            continue
        e = float(np.sum(r[a:b + 1] ** 2) * dt)
        out.append({"channel": ch.name, "t_start": float((ch.t[a] - t_ref) * 1e3),
                    "t_end": float((ch.t[b] - t_ref) * 1e3), "energy": e,
                    "peak_residual": float(r[a:b + 1][np.argmax(np.abs(r[a:b + 1]))]),
                    "unit": ch.unit})
    return sorted(out, key=lambda w: -w["energy"])
