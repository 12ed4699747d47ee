"""Rows of bytes in and out of an MCAP chunk buffer: gathered (:func:`rows_at`, reading) and
scattered (:func:`scatter`, writing) with strided copies where the offsets repeat a pattern,
or a compiled loop (numba, cached) for the scatter (``bagio.chunks``)."""

from __future__ import annotations

import numpy as np


def period(offsets: np.ndarray):
    """(q, step) when ``offsets`` repeat a pattern of q ≤ 16 steps (``offsets[i + q] -
    offsets[i] == step``: topics interleaved by log time, each topic's messages one size), else
    None."""
    n = len(offsets)
    d = np.diff(offsets)
    for q in range(1, min(16, n) + 1):
        if q >= n:
            return q, 0
        if np.array_equal(d[q:], d[:-q]):
            return q, int(offsets[q] - offsets[0])
    return None


def strided(b: np.ndarray, start: int, count: int, step: int, n: int) -> np.ndarray:
    """``count`` rows of ``n`` bytes of ``b`` from ``start``, ``step`` bytes apart (a view)."""
    return np.lib.stride_tricks.as_strided(b[start:], (count, n), (step, 1))


def rows_at(b: np.ndarray, starts: np.ndarray, n: int) -> np.ndarray:
    """The ``n`` bytes at each of ``starts`` in ``b``, as an N×n array: strided copies when the
    rows repeat a pattern (:func:`period`), else a row gather through a sliding window (no
    index array of N×n elements)."""
    per = period(starts) if len(starts) > 1 else None
    if per is not None and (per[1] > 0 or per[0] >= len(starts)):
        q, step = per
        out = np.empty((len(starts), n), np.uint8)
        for r in range(min(q, len(starts))):
            sub = starts[r::q]
            out[r::q] = strided(b, int(sub[0]), len(sub), step, n)
        return out
    win = np.lib.stride_tricks.sliding_window_view(b, n) if n else np.zeros((len(b), 0),
                                                                            np.uint8)
    return win[starts]


def scatter(buf: np.ndarray, dest: np.ndarray, rows: np.ndarray) -> None:
    """``buf[dest[i]:dest[i] + L] = rows[i]`` for every row: compiled (:func:`scatter_rows`,
    numba, cached) where numba is installed; else strided copies when the destinations
    repeat a pattern (:func:`period`), else one scatter through a byte index. (Measured on a
    30 s ``simulate``, 240 000 rows, 57 MB: the NumPy paths 0.7 s, the pattern search 0.2 s
    of it, since the 50 Hz figure markers break the pattern of the 1 kHz topics.)"""
    from ..model.jit import compiled
    fn = compiled(scatter_rows)
    if fn is not None:
        fn(buf, np.ascontiguousarray(dest, np.int64), np.ascontiguousarray(rows, np.uint8))
        return
    n, L = rows.shape
    per = period(dest)
    if per is None:
        buf[(dest[:, None] + np.arange(L)).ravel()] = rows.ravel()
        return
    q, step = per
    for r in range(min(q, n)):
        sub = dest[r::q]
        strided(buf, int(sub[0]), len(sub), step, L)[:] = rows[r::q]


def scatter_rows(buf, dest, rows):
    """The row copies of :func:`scatter`, one loop (numba-compilable)."""
    n, L = rows.shape
    for i in range(n):
        o = dest[i]
        for j in range(L):
            buf[o + j] = rows[i, j]
