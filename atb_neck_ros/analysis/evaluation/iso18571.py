"""ISO/TS 18571:2014 objective rating of a comparison curve against a reference curve.

Corridor (Z), phase (E_P), magnitude (E_M, on the DTW-warped time-shifted curves) and slope
(E_S) scores, and R = 0.4·Z + 0.2·E_P + 0.2·E_M + 0.2·E_S, for curves sampled at 10 kHz.
Defaults as the standard: a0 = 0.05, b0 = 0.5, kz = 2, kp = kM = 1, εP* = 0.2 (init_min 0.8),
εM* = 0.5, εS* = 2, DTW band 10 %.

Why not the OpenVT package ``objective-rating-metrics`` (the field's reference implementation):
measured here, importing it takes 2.3 s, its first call 8.3 s (numba JIT in its DTW) and later
calls 1.6 s for 5 000 samples, with a full N×N cost matrix. This module follows the same
algorithm (same shift search and tie rule, same DTW step pattern and backtrack order), with
a banded anti-diagonal DTW; test/analysis/test_iso18571.py holds it to 0.01 of the package on
every sub-score.
"""

from __future__ import annotations

import math

import numpy as np

BANDS = ((0.94, "excellent"), (0.80, "good"), (0.58, "fair"), (-1.0, "poor"))


def rating_band(r: float) -> str:
    """ISO/TS 18571 grade: excellent > 0.94, good > 0.80, fair > 0.58, else poor."""
    for lo, name in BANDS:
        if r > lo:
            return name
    return "poor"


def _shift_search(ref, cmp_, max_shift):
    """Time shift maximising the cross-correlation (comparison moved left first, minimum
    shift on ties), as ISO/TS 18571 §5.2 and the OpenVT code. Returns (n_eps, sign, rho)."""
    n = len(ref)
    w = int(math.floor(n * max_shift) + 1)
    a = ref - ref.mean()
    b = cmp_ - cmp_.mean()
    # Σ_i a[i]·b[i+m] for all lags via FFT; Pearson of each overlap from prefix sums
    full = _fft_convolve(b, a[::-1])                       # index n-1+m: Σ a[i] b[i+m]
    ca, cb = np.r_[0.0, np.cumsum(a)], np.r_[0.0, np.cumsum(b)]
    ca2, cb2 = np.r_[0.0, np.cumsum(a * a)], np.r_[0.0, np.cumsum(b * b)]

    def pearson(m, left):
        L = n - m
        if left:      # ref[:-m] vs cmp[m:]
            sa, sa2 = ca[L], ca2[L]
            sb, sb2 = cb[n] - cb[m], cb2[n] - cb2[m]
            sab = full[n - 1 + m]
        else:         # ref[m:] vs cmp[:-m]
            sa, sa2 = ca[n] - ca[m], ca2[n] - ca2[m]
            sb, sb2 = cb[L], cb2[L]
            sab = full[n - 1 - m]
        cov = sab - sa * sb / L
        va, vb = sa2 - sa * sa / L, sb2 - sb * sb / L
        with np.errstate(invalid="ignore", divide="ignore"):    # a flat curve: no correlation
            return cov / np.sqrt(va * vb)

    m = np.arange(1, w)
    cands = np.empty(1 + 2 * len(m))
    cands[0] = pearson(np.array([0]), True)[0] if n else 0.0
    cands[1::2] = pearson(m, True)
    cands[2::2] = pearson(m, False)
    cands = np.nan_to_num(cands, nan=-np.inf)
    k = int(np.argmax(cands))                              # first maximum = the tie rule
    if k == 0:
        return 0, 0, float(cands[0])
    return int(m[(k - 1) // 2]), (1 if k % 2 else -1), float(cands[k])


def _fast_len(n: int) -> int:
    """The smallest 5-smooth number ≥ n (scipy.fft.next_fast_len(n, real=True))."""
    best, p5 = 2 * n, 1
    while p5 < 2 * n:
        p35 = p5
        while p35 < 2 * n:
            m = p35
            while m < n:
                m *= 2
            best = min(best, m)
            p35 *= 3
        p5 *= 5
    return best


def _fft_convolve(a, b):
    """The full linear convolution, as ``scipy.signal.fftconvolve(a, b, "full")`` computes it
    for real 1-D input (real FFTs of the next 5-smooth length ≥ the output): the same numbers
    to the bit here (numpy's and scipy's FFTs are the same pocketfft), without importing
    scipy.signal (≈ 2 s on this machine, half a compare)."""
    n = len(a) + len(b) - 1
    L = _fast_len(n)
    return np.fft.irfft(np.fft.rfft(a, L) * np.fft.rfft(b, L), L)[:n].copy()


def _dtw_warp(x, y, window):
    """DTW of x against y in a Sakoe–Chiba band |i − j| ≤ ceil(window·n) − 1, steps
    (−1,0), (0,−1), (−1,−1) with unit weight, backtracked from the end choosing the first
    minimum in that order: compiled (:func:`dtw_path`, the same sums in the same order, so
    the same path), else along anti-diagonals (vectorised NumPy, ~15 calls per diagonal:
    0.3-0.5 s a channel of 6 000 samples here)."""
    band = int(math.ceil(window * len(x))) - 1
    from ...model.jit import compiled as compile_cached
    compiled = compile_cached(dtw_path, error_model="numpy")
    if compiled is not None:
        pi, pj = compiled(np.ascontiguousarray(x, float), np.ascontiguousarray(y, float), band)
        return x[pi], y[pj]
    return _dtw_numpy(x, y, band)


def dtw_path(x, y, band):
    """The DTW path (index arrays into x and y, start to end) of :func:`_dtw_warp`, cell by
    cell along the anti-diagonals (numba-compilable)."""
    n = len(x)
    inf = np.inf
    lo = np.empty(2 * n - 1, np.int64)
    at = np.zeros(2 * n, np.int64)                 # choices of diagonal k: at[k]..at[k+1]
    for k in range(2 * n - 1):
        lo[k] = max(0, k - n + 1, int(math.ceil((k - band) / 2)))
        hi = min(n - 1, k, int(math.floor((k + band) / 2)))
        at[k + 1] = at[k] + hi - lo[k] + 1
    ch = np.zeros(at[2 * n - 1], np.uint8)
    prev2, prev1, cur = np.full(n, inf), np.full(n, inf), np.full(n, inf)
    for k in range(2 * n - 1):
        cur[:] = inf
        for i in range(lo[k], lo[k] + at[k + 1] - at[k]):
            d = x[i] - y[k - i]
            if k == 0:
                cur[i] = d * d
                continue
            best, c = (prev1[i - 1] if i >= 1 else inf), 0          # (i-1, j)
            if prev1[i] < best:                                     # (i, j-1)
                best, c = prev1[i], 1
            if i >= 1 and prev2[i - 1] < best:                      # (i-1, j-1)
                best, c = prev2[i - 1], 2
            cur[i] = d * d + best
            ch[at[k] + i - lo[k]] = c
        prev2, prev1, cur = prev1, cur, prev2
    pi, pj = np.empty(2 * n - 1, np.int64), np.empty(2 * n - 1, np.int64)
    i = j = n - 1
    m = 0
    pi[0], pj[0] = i, j
    while i or j:
        k = i + j
        c = ch[at[k] + i - lo[k]]
        if c != 1:
            i -= 1
        if c != 0:
            j -= 1
        m += 1
        pi[m], pj[m] = i, j
    return pi[m::-1].copy(), pj[m::-1].copy()


def _dtw_numpy(x, y, band):
    """:func:`dtw_path`'s warped curves in NumPy, a diagonal at a time."""
    n = len(x)
    inf = np.inf
    prev2 = prev1 = None            # D on diagonals k-2, k-1 (full-length, inf outside)
    choices = []
    lo_hi = []
    for k in range(2 * n - 1):
        lo = max(0, k - n + 1, int(math.ceil((k - band) / 2)))
        hi = min(n - 1, k, int(math.floor((k + band) / 2)))
        i = np.arange(lo, hi + 1)
        cost = (x[i] - y[k - i]) ** 2
        cur = np.full(n, inf)
        if k == 0:
            cur[0] = cost[0]
            ch = np.zeros(1, np.uint8)
        else:
            up = np.full(len(i), inf)
            left = np.full(len(i), inf)
            diag = np.full(len(i), inf)
            ok = i >= 1
            up[ok] = prev1[i[ok] - 1]                       # (i-1, j)
            left = prev1[i].copy() if prev1 is not None else left   # (i, j-1)
            if prev2 is not None:
                diag[ok] = prev2[i[ok] - 1]                 # (i-1, j-1)
            stack = np.vstack([up, left, diag])
            ch = np.argmin(stack, axis=0).astype(np.uint8)
            cur[i] = cost + stack[ch, np.arange(len(i))]
        choices.append(ch)
        lo_hi.append(lo)
        prev2, prev1 = prev1, cur
    # backtrack from (n-1, n-1)
    i = j = n - 1
    path = [(i, j)]
    step = ((-1, 0), (0, -1), (-1, -1))
    while i or j:
        k = i + j
        c = choices[k][i - lo_hi[k]]
        di, dj = step[c]
        i, j = i + di, j + dj
        path.append((i, j))
    path = np.array(path[::-1])
    return x[path[:, 0]], y[path[:, 1]]


def _slope(y, dt):
    d = np.gradient(y, dt)
    out = np.zeros(len(d))
    for idx, nr in enumerate((1, 3, 5, 7)):
        out[idx] = d[:nr].sum() / nr
        out[-idx - 1] = d[-nr:].sum() / nr
    out[4:-4] = np.convolve(d, np.ones(9) / 9, mode="valid")
    return out


def iso18571(reference, comparison, dt: float = 1e-4, a0=0.05, b0=0.5, kz=2, kp=1, km=1,
             eps_m=0.5, e_s=2.0, init_min=0.8, weights=(0.4, 0.2, 0.2, 0.2)) -> dict:
    """ISO/TS 18571 scores of ``comparison`` (e.g. the model) against ``reference``
    (e.g. the test), equal-length arrays sampled every ``dt`` s (10 kHz per the standard).

    Returns dict(corridor, phase, magnitude, slope, overall, rating, shift_ms).
    """
    ref = np.asarray(reference, float)
    cmp_ = np.asarray(comparison, float)
    if ref.shape != cmp_.shape or ref.ndim != 1 or len(ref) < 20:
        raise ValueError("ISO/TS 18571 needs two equal-length 1-D curves of ≥ 20 samples")
    n = len(ref)
    max_shift = round(1.0 - init_min, 2)
    # corridor, on the unshifted curves
    t_norm = np.abs(ref).max()
    inner, outer = a0 * t_norm, b0 * t_norm
    d = np.abs(ref - cmp_)
    with np.errstate(invalid="ignore", divide="ignore"):
        ci = ((outer - d) / (outer - inner)) ** kz
    ci[d < inner] = 1.0
    ci[d > outer] = 0.0
    z = float(ci.sum() / n)
    # phase
    n_eps, sign, _ = _shift_search(ref, cmp_, max_shift)
    thr = n * max_shift
    e_p = 1.0 if n_eps == 0 else (0.0 if n_eps >= thr else ((thr - n_eps) / thr) ** kp)
    if n_eps == 0:
        r_s, c_s = ref, cmp_
    elif sign > 0:                        # comparison shifted left
        r_s, c_s = ref[:-n_eps], cmp_[n_eps:]
    else:
        r_s, c_s = ref[n_eps:], cmp_[:-n_eps]
    # magnitude, on the DTW-warped shifted curves
    cw, rw = _dtw_warp(c_s, r_s, 0.1)
    e_mag = np.abs(cw - rw).sum() / np.abs(rw).sum()
    e_m = 1.0 if e_mag == 0 else (0.0 if e_mag > eps_m else ((eps_m - e_mag) / eps_m) ** km)
    # slope, on the shifted curves
    sc, sr = _slope(c_s, dt), _slope(r_s, dt)
    e_sl = np.abs(sc - sr).sum() / np.abs(sr).sum()
    e_sc = 1.0 if e_sl <= 0 else (0.0 if e_sl >= e_s else (e_s - e_sl) / e_s)
    wz, wp, wm, ws = weights
    r = wz * z + wp * e_p + wm * e_m + ws * e_sc
    return {"corridor": z, "phase": float(e_p), "magnitude": float(e_m), "slope": float(e_sc),
            "overall": float(r), "rating": rating_band(r), "shift_ms": sign * n_eps * dt * 1e3}
