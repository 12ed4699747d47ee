"""The model's body as a moving figure: where its points are, and the primitives that draw them.

Points come from the model's own kinematics (the chain of ``model/chain.py``): with
R(φ)(x, z) = (x cos φ + z sin φ, −x sin φ + z cos φ) the rotation about +y and the torso's
C7–T1 point T1 = (0, torso_dz),

    C7–T1 joint  p1      = T1 + (0, −s)                (the slip joint's travel: T1 → p1)
    neck CG              = p1 + R(θ1)·r_N
    occipital condyle OC = p1 + R(θ1)·r_12
    head CG              = OC + R(θ1 + θ2)·r_H         (the model's: helmet mass included)
    head IMU point       = OC + R(θ1 + θ2)·r_IMU      (the head's own CG before added mass)
    helmet mass          = head IMU point + R(θ1 + θ2)·(dx, dz)   (helmet_mass enabled)
    mask target          = head IMU point + R(θ1 + θ2)·IMU_TO_MASK_TARGET

Frame ``seat`` (REP-103: x forward, y left, z up; the planar model has y = 0), translated so
that its origin is the C7–T1 point at rest on the torso: the model does not know where on the
seat the torso sits. Measured targets (a bag's ``/head/position``, ``/chest/position``, in the
camera's seat coordinates) are drawn translated by one offset, chosen so that the measured
mask target starts where the model's does (:func:`registration`); what moves afterwards is
what was measured.

Everything here is plain arrays: :func:`body_points` takes model output rows
(``OUTPUT_FIELDS``), one or many; :func:`primitives` turns one instant into figure primitives
(spheres, lines, text) for the Foxglove markers and the report's side view alike;
:class:`Decimator` is the one rule for which drive samples get a figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .segments import IMU_TO_MASK_TARGET
from .simulator import FIELD
from ..topics import CHEST_POSITION, HEAD_POSITION

POINTS = ("t1", "joint", "neck_cg", "oc", "head_imu", "head_cg", "helmet", "mask")
TRAIL_S = 1.0            # s of head-CG path the figure keeps
HEAD_RADIUS = 0.085      # m, the drawn head (a sphere about the head's own CG; drawing only)
MEASURED_TOPICS = {"mask": HEAD_POSITION, "chest": CHEST_POSITION}

# colours (r, g, b, a): predicted warm, measured blue, as the Foxglove layout's plots
PREDICTED = (0.96, 0.47, 0.30, 1.0)
MEASURED = (0.31, 0.60, 0.89, 1.0)
TORSO = (0.55, 0.55, 0.55, 1.0)
SLIP = (0.85, 0.10, 0.10, 1.0)


def _rot(phi, v):
    x, z = v
    c, s = np.cos(phi), np.sin(phi)
    return x * c + z * s, -x * s + z * c


def body_points(segments, rows, helmet=None) -> dict:
    """Point name -> (x, z) m in frame ``seat`` (module docstring) of model output rows.

    ``segments``: the built model's (``Model.segments``: helmet mass already combined into
    the head CG); ``rows``: one output row or an N×len(OUTPUT_FIELDS) array; ``helmet``:
    the helmet_mass parameters {dm, dx, dz} when enabled (its point mass is drawn), else None.
    Values are floats for one row, arrays for many. ``helmet`` is absent from the result
    when no helmet mass is enabled.
    """
    r = np.asarray(rows, float)
    col = (lambda name: r[FIELD[name]]) if r.ndim == 1 else (lambda name: r[:, FIELD[name]])
    s, th1, phi = col("slip"), col("theta1"), col("theta1") + col("theta2")
    up = col("torso_dz")
    zero = 0.0 * up
    out = {"t1": (zero, up), "joint": (zero, up - s)}
    px, pz = out["joint"]

    def at(base, angle, v):
        dx, dz = _rot(angle, v)
        return base[0] + dx, base[1] + dz
    out["neck_cg"] = at((px, pz), th1, segments.c7t1_to_neck_cg)
    out["oc"] = at((px, pz), th1, segments.c7t1_to_oc)
    out["head_cg"] = at(out["oc"], phi, segments.oc_to_head_cg)
    out["head_imu"] = at(out["oc"], phi, segments.oc_to_head_imu)
    if helmet and helmet.get("dm", 0.0) > 0.0:
        out["helmet"] = at(out["head_imu"], phi, (helmet["dx"], helmet["dz"]))
    out["mask"] = at(out["head_imu"], phi, IMU_TO_MASK_TARGET)
    if r.ndim == 1:
        out = {k: (float(x), float(z)) for k, (x, z) in out.items()}
    return out


def model_points(model, rows) -> dict:
    """:func:`body_points` of a built :class:`~atb_neck_ros.model.model.Model`."""
    return body_points(model.segments, rows, model.spec.effects.get("helmet_mass"))


def registration(measured_mask_xz, predicted_mask_xz):
    """The (x, z) offset (m) added to every measured target: the measured mask target at the
    first measured instant moved onto the model's mask target then."""
    return (predicted_mask_xz[0] - measured_mask_xz[0],
            predicted_mask_xz[1] - measured_mask_xz[1])


class Decimator:
    """Which drive samples get a figure: the first, then each one at least 1/``rate_hz`` of
    stamp time after the last that did (0.1 % slack for stamp rounding), so a 1 kHz drive
    at 50 Hz gives every 20th sample. ``rate_hz`` ≤ 0: none."""

    def __init__(self, rate_hz: float):
        self.period_ns = int(round(1e9 / rate_hz)) if rate_hz > 0 else None
        self.last_ns = None

    def due(self, stamp_ns: int) -> bool:
        if self.period_ns is None:
            return False
        if self.last_ns is not None and \
                0 <= stamp_ns - self.last_ns < self.period_ns - self.period_ns // 1000:
            return False
        self.last_ns = stamp_ns          # (a stamp that went back: a new pass, start again)
        return True

    def reset(self) -> None:
        self.last_ns = None


def decimate(stamps_ns, rate_hz: float) -> np.ndarray:
    """Indices of the drive samples :class:`Decimator` picks (what the node publishes).
    Stamps in order: each pick is the first stamp at least a period less the slack after
    the last pick (a binary search a figure, not a test a sample)."""
    ns = np.asarray(stamps_ns, np.int64)
    d = Decimator(rate_hz)
    if d.period_ns is None or not len(ns):
        return np.zeros(0, np.int64)
    if not np.any(np.diff(ns) < 0):
        gap, out, k = d.period_ns - d.period_ns // 1000, [0], 0
        while True:
            k = max(k + 1, int(np.searchsorted(ns, ns[k] + gap, side="left")))
            if k >= len(ns):
                return np.array(out, np.int64)
            out.append(k)
    return np.array([k for k, ns in enumerate(np.asarray(stamps_ns, np.int64).tolist())
                     if d.due(ns)], np.int64)


@dataclass
class Trail:
    """The head-CG path over the last ``span_s`` seconds of figure stamps."""

    span_s: float = TRAIL_S
    points: list = field(default_factory=list)      # [(t s, x m, z m)]

    def add(self, t, x, z) -> list:
        if self.points and t < self.points[-1][0]:
            self.points.clear()                    # stamps went back: a new pass
        self.points.append((t, x, z))
        while self.points[0][0] < t - self.span_s:
            self.points.pop(0)
        return [(x_, z_) for _, x_, z_ in self.points]


@dataclass(frozen=True)
class Primitive:
    """One drawn thing: ``kind`` sphere (``points[0]``, diameter ``size`` m), line (a polyline
    through ``points``, width ``size`` m) or text (at ``points[0]``, height ``size`` m);
    ``name`` "predicted/<part>" or "measured/<part>"; points (x, y, z) m in frame ``seat``."""

    name: str
    kind: str
    points: tuple
    size: float
    color: tuple
    text: str = ""


def _p3(xz):
    x, z = xz
    if isinstance(x, np.ndarray):
        return (x, 0.0, z)
    return (float(x), 0.0, float(z))


def primitives(points: dict, trail=(), measured=None) -> list:
    """The figure at one instant: the predicted body (torso top, slip travel, neck, head,
    helmet, mask target, head-CG path) and the measured targets, or a note saying there are
    none. ``points``: :func:`body_points` of one row; ``trail``: head-CG (x, z) path;
    ``measured``: {"mask": (x, z), "chest": (x, z)} registered (either may be missing), or
    None/empty when the recording has no position topics.

    The same figure at many instants: every coordinate an array of one length (the trail as
    many points and the same parts measured at every instant); the primitives' coordinates
    are then those arrays (0.0 for y), as :func:`bulk_frames` uses it."""
    p = {k: _p3(v) for k, v in points.items()}
    below = (p["t1"][0], 0.0, p["t1"][2] - 0.25)
    out = [Primitive("predicted/torso", "line", (below, p["t1"]), 0.03, TORSO),
           Primitive("predicted/t1", "sphere", (p["t1"],), 0.025, TORSO),
           Primitive("predicted/slip_travel", "line", (p["t1"], p["joint"]), 0.012, SLIP),
           Primitive("predicted/neck", "line", (p["joint"], p["oc"]), 0.025, PREDICTED),
           Primitive("predicted/neck_cg", "sphere", (p["neck_cg"],), 0.018, PREDICTED),
           Primitive("predicted/oc", "sphere", (p["oc"],), 0.015, PREDICTED),
           Primitive("predicted/head", "sphere", (p["head_imu"],), 2 * HEAD_RADIUS,
                     PREDICTED[:3] + (0.35,)),
           Primitive("predicted/head_cg", "sphere", (p["head_cg"],), 0.02, PREDICTED),
           Primitive("predicted/mask", "sphere", (p["mask"],), 0.015, PREDICTED)]
    if "helmet" in p:
        out.append(Primitive("predicted/helmet_mass", "sphere", (p["helmet"],), 0.025,
                             (0.2, 0.2, 0.2, 1.0)))
    if len(trail) >= 2:
        out.append(Primitive("predicted/head_cg_path", "line", tuple(_p3(q) for q in trail),
                             0.004, PREDICTED[:3] + (0.7,)))
    top = (p["head_cg"][0], 0.0, p["head_cg"][2] + 0.16)
    out.append(Primitive("predicted/label", "text", (top,), 0.025, PREDICTED,
                         "predicted (model); slip travel red"))
    measured = {k: v for k, v in (measured or {}).items() if v is not None}
    for part, xz in sorted(measured.items()):
        out.append(Primitive(f"measured/{part}", "sphere", (_p3(xz),), 0.02, MEASURED))
    note = (top[0], 0.0, top[2] + 0.04)
    out.append(Primitive("measured/label", "text", (note,), 0.025, MEASURED,
                         "measured (" + ", ".join(MEASURED_TOPICS[k] for k in sorted(measured))
                         + ")" if measured else
                         "no measured positions (no /head/position or /chest/position)"))
    return out


class LiveFigure:
    """The figure over a stream of drive samples, for the node and ``simulate`` alike:
    :meth:`due` (the :class:`Decimator`), :meth:`measured` (a position sample, any order
    between figures), :meth:`frame` (the primitives at a drive sample), :meth:`reset` (a new
    pass: trail, registration and measured samples forgotten)."""

    KEEP = 64                 # measured samples kept per target (> one figure period at 500 Hz)

    def __init__(self, model, rate_hz: float):
        self.model = model
        self.decimator = Decimator(rate_hz)
        self.reset()

    def reset(self) -> None:
        self.decimator.reset()
        self.trail = Trail()
        self.offset = None
        self.samples = {part: [] for part in MEASURED_TOPICS}

    def due(self, stamp_ns: int) -> bool:
        return self.decimator.due(stamp_ns)

    def measured(self, part: str, stamp_ns: int, x: float, z: float) -> None:
        """A measured target sample (``part`` "mask" or "chest"; seat-frame x, z m)."""
        kept = self.samples[part]
        kept.append((stamp_ns, x, z))
        if len(kept) > self.KEEP:
            del kept[0]

    def _at(self, part, stamp_ns):
        """The latest sample of ``part`` stamped at or before ``stamp_ns``, if any."""
        best = None
        for s in self.samples[part]:
            if s[0] <= stamp_ns and (best is None or s[0] >= best[0]):
                best = s
        return None if best is None else best[1:]

    def frame(self, stamp_ns: int, row) -> list:
        """The primitives at a drive sample (its model output row)."""
        pts = model_points(self.model, row)
        trail = self.trail.add(stamp_ns * 1e-9, *pts["head_cg"])
        now = {part: self._at(part, stamp_ns) for part in MEASURED_TOPICS}
        if self.offset is None and now["mask"] is not None:
            self.offset = registration(now["mask"], pts["mask"])
        shown = {} if self.offset is None else {
            part: (xz[0] + self.offset[0], xz[1] + self.offset[1])
            for part, xz in now.items() if xz is not None}
        return primitives(pts, trail, shown)


def stream_frames(model, stamps_ns, rows, rate_hz: float, measured=None):
    """What :class:`LiveFigure` draws over a whole run, as the node would: [(row index,
    primitives)] at the decimated drive samples. ``measured``: part -> (stamps ns, x m, z m)
    arrays of the bag's position topics; each figure sees the samples stamped up to its own
    stamp. A stamp that goes back starts a new pass (as the node's reset)."""
    live = LiveFigure(model, rate_hz)
    feed = {part: iter(zip(*(np.asarray(a).tolist() for a in series)))
            for part, series in (measured or {}).items()}
    nxt = {part: next(it, None) for part, it in feed.items()}
    out, last = [], None
    for k, ns in enumerate(np.asarray(stamps_ns, np.int64).tolist()):
        if last is not None and ns < last:
            live.reset()
        last = ns
        if not live.due(ns):
            continue
        for part, it in feed.items():
            while nxt[part] is not None and nxt[part][0] <= ns:
                live.measured(part, *nxt[part])
                nxt[part] = next(it, None)
        out.append((k, live.frame(ns, rows[k])))
    return out


def bulk_frames(model, stamps_ns, rows, rate_hz: float, measured=None):
    """:func:`stream_frames` computed over the whole record at once, for a record of one
    pass (stamps never going back) and measured stamps in order; None otherwise (the caller
    then takes :func:`stream_frames`). Returns [(row indices, primitives)]: the figures that
    share one layout (trail length, parts measured), in :func:`primitives`' array form, with
    the same numbers as :func:`stream_frames`' to the bit (:class:`LiveFigure`'s rules:
    the trail of the last ``TRAIL_S`` of figure stamps, each target's latest sample at or
    before the figure's stamp, the registration at the first figure with a mask sample)."""
    ns = np.asarray(stamps_ns, np.int64)
    series = {part: (np.asarray(s[0], np.int64), np.asarray(s[1], float), np.asarray(s[2], float))
              for part, s in (measured or {}).items()}
    if np.any(np.diff(ns) < 0) or any(np.any(np.diff(s[0]) < 0) for s in series.values()):
        return None
    idx = decimate(ns, rate_hz)
    if not len(idx):
        return []
    sel = np.ascontiguousarray(np.asarray(rows, float)[idx])
    pts = {k: (np.ascontiguousarray(x), np.ascontiguousarray(z))
           for k, (x, z) in model_points(model, sel).items()}
    t = ns[idx] * 1e-9
    first = np.searchsorted(t, t - TRAIL_S, side="left")    # Trail.add: drop t_i < t − span
    n_trail = np.arange(len(idx)) - first + 1
    now = {}                                                # part -> sample index, −1 none
    for part in MEASURED_TOPICS:
        s = series.get(part)
        now[part] = (np.searchsorted(s[0], ns[idx], side="right") - 1 if s is not None
                     else np.full(len(idx), -1))
    reg = np.flatnonzero(now["mask"] >= 0)
    if len(reg):
        j, m = reg[0], now["mask"][reg[0]]
        offset = registration((float(series["mask"][1][m]), float(series["mask"][2][m])),
                              (float(pts["mask"][0][j]), float(pts["mask"][1][j])))
        shown = {part: (k >= 0) & (np.arange(len(idx)) >= j) for part, k in now.items()}
    else:
        shown = {part: np.zeros(len(idx), bool) for part in now}
    parts = sorted(shown)
    key = np.where(n_trail >= 2, n_trail, 0) * 2 ** len(parts) + sum(
        shown[p].astype(np.int64) << b for b, p in enumerate(parts))
    order = np.argsort(key, kind="stable")
    cuts = np.flatnonzero(np.diff(key[order])) + 1
    out = []
    for at in np.split(order, cuts):                 # the figures of one layout
        n = int(key[at[0]]) >> len(parts)
        p = {name: (x[at], z[at]) for name, (x, z) in pts.items()}
        hx, hz = pts["head_cg"]
        trail = [(hx[at - (n - 1 - i)], hz[at - (n - 1 - i)]) for i in range(n)]
        meas = {}
        for part in parts:
            if shown[part][at[0]]:
                s, m = series[part], now[part][at]
                meas[part] = (s[1][m] + offset[0], s[2][m] + offset[1])
        out.append((idx[at], primitives(p, trail, meas)))
    return out
