"""Response corridors of a group of records, the field's way: ARCGen's arc-length corridors.

Hartlen D.C. & Cronin D.S. (2022), "Arc-Length Re-Parametrization and Signal Registration to
Determine a Characteristic Average and Statistical Response Corridors of Biomechanical Data",
Front. Bioeng. Biotechnol. 10:843148 — by the authors whose ARCGen repository holds the NBDL
volunteers' processed files. Each curve (t, y) is re-parameterised by its normalised arc length (both axes
scaled by the group's mean extremes), registered (a warping of the arc length per curve that
maximises the cross-correlation, penalised), and at each arc length the group's mean point and
its standard deviation in t and in y (ddof 1) give an ellipse; the corridor is the envelope of
the ellipses (``k_sd`` standard deviations: 1 = the ±1 SD corridors of the literature).

The computation is the ``arcgen-python`` package's (GPL-3.0, the authors' port): an OPTIONAL
extra of this Apache-2.0 package (``pip install 'atb_neck_ros[corridors]'``), imported inside
:func:`corridor` only, never when this module is imported. A group of identical curves has no
spread: ARCGen's ellipses are undefined there (0/0), and its corridor is the curve itself.

Records in (arrays), corridors out (:class:`Corridor`); no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import UserError
from ..evaluation import record_frame

DEPENDS = ("arcgen-python",)       # what a corridor depends on besides its inputs and this code
INSTALL = ("response corridors need the optional package arcgen-python (GPL-3.0): "
           "pip install 'atb_neck_ros[corridors]'")


@dataclass(frozen=True)
class Corridor:
    """One channel's corridor: arrays of (t s, value) rows.

    ``average``: ARCGen's characteristic average; ``lower`` / ``upper``: its inner and outer
    corridor, named by value (for a time history, ``upper`` lies above the average, ``lower``
    below), each running from the response's start to its end. They need not span the whole
    average: where the group's spread is too small for the extraction grid they stop short
    (Hartlen & Cronin's note; no minimum width is imposed)."""

    channel: str
    unit: str
    average: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    k_sd: float
    n_curves: int

    def polygon(self) -> np.ndarray:
        """The closed band (upper forward, lower backward): what a figure fills."""
        return np.vstack([self.upper, self.lower[::-1], self.upper[:1]])

    def inside(self, t, y) -> np.ndarray:
        """Whether each point (t s, y) lies inside the band (boolean array)."""
        from matplotlib.path import Path
        pts = np.column_stack([np.asarray(t, float), np.asarray(y, float)])
        return Path(self.polygon()).contains_points(pts)


def _arcgen():
    try:
        from arcgen import arcgen
    except ImportError:
        raise UserError(INSTALL) from None
    return arcgen


def _from_start(curve: np.ndarray, start: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``curve`` running from the end nearer ``start`` (distances in ``scale`` units)."""
    d0 = np.hypot(*((curve[0] - start) / scale))
    d1 = np.hypot(*((curve[-1] - start) / scale))
    return curve if d0 <= d1 else curve[::-1]


def _above(a: np.ndarray, b: np.ndarray, avg: np.ndarray) -> bool:
    """Whether corridor ``a`` lies above ``b``: their mean value against the average's over
    the times both cover."""
    t = avg[:, 0]
    ya = np.interp(t, *_sorted(a)) - avg[:, 1]
    yb = np.interp(t, *_sorted(b)) - avg[:, 1]
    return float(np.mean(ya - yb)) > 0.0


def _sorted(c: np.ndarray):
    k = np.argsort(c[:, 0], kind="stable")
    return c[k, 0], c[k, 1]


def corridor(curves, channel: str = "", unit: str = "", k_sd: float = 1.0,
             n_points: int = 250, resolution: int = 250, warp_points: int = 2,
             warp_penalty: float = 1e-2) -> Corridor:
    """ARCGen's characteristic average and ±``k_sd`` SD corridors of ``curves`` [(t, y)
    arrays], ARCGen's defaults (250 arc-length points, a 250 × 250 extraction grid, two
    interior warping control points, penalty 0.01, magnitude normalisation on)."""
    data = [np.column_stack([np.asarray(t, float), np.asarray(y, float)]) for t, y in curves]
    if len(data) < 2:
        raise UserError(f"corridor of {channel or 'a channel'}: needs at least two curves")
    first = data[0]
    if all(d.shape == first.shape and np.array_equal(d, first) for d in data[1:]):
        # no spread: every ellipse is a point, and the corridor is the curve (module doc)
        return Corridor(channel, unit, first.copy(), first.copy(), first.copy(), k_sd,
                        len(data))
    arcgen = _arcgen()
    with np.errstate(divide="ignore", invalid="ignore"):   # its ellipses at zero SD
        avg, inner, outer, _, _ = arcgen(data, nResamplePoints=n_points,
                                         CorridorRes=resolution, Diagnostics="off",
                                         NormalizeSignals="on", EllipseKFact=k_sd,
                                         nWarpCtrlPts=warp_points,
                                         WarpingPenalty=warp_penalty)
    avg, inner, outer = (np.asarray(a, float) for a in (avg, inner, outer))
    scale = np.ptp(avg, axis=0)
    scale[scale == 0] = 1.0
    inner, outer = (_from_start(c, avg[0], scale) for c in (inner, outer))
    lower, upper = (inner, outer) if _above(outer, inner, avg) else (outer, inner)
    return Corridor(channel, unit, avg, lower, upper, k_sd, len(data))


def windowed(t, y, window=record_frame.WINDOW):
    """(t, y) over ``window`` (s from the curve's first sample), t from that sample."""
    t = np.asarray(t, float) - float(t[0])
    sel = (t >= window[0]) & (t <= window[1])
    return t[sel], np.asarray(y, float)[sel]


def _channel(args) -> Corridor:
    curves, name, unit, k_sd = args
    # no registration: the records share the sled's time zero, so their time axes already
    # agree, and warping them (two control points) cost 14-68 s a channel against 8-16 s
    return corridor(curves, name, unit, k_sd, warp_points=0)


def record_corridors(records, window=record_frame.WINDOW, k_sd: float = 1.0,
                     map_=map, memo=None) -> dict:
    """{channel: Corridor} of the four record-frame channels (``record_frame.CHANNELS``)
    over ``window`` of each record. ``records``: [(t s, {channel: values})], each the
    measured curves of one record (:func:`record_frame.measured_curves`), t from its zero
    (its first sample). ``map_``: how the four are computed (e.g. a process pool's map);
    ``memo``: ``(parts, compute) -> value``, a cache by content the caller provides
    (``atb_neck_ros.cache.memo("corridors", corridors, dists=corridors.DEPENDS)``)."""
    if memo is not None:
        return memo((window, k_sd, records),
                    lambda: record_corridors(records, window, k_sd, map_))
    tasks = [([windowed(t, c[name], window) for t, c in records], name, unit, k_sd)
             for name, unit in record_frame.CHANNELS.items()]
    return {task[1]: c for task, c in zip(tasks, map_(_channel, tasks))}
