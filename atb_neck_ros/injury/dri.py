"""Dynamic Response Index from the seat (docs/design.md §5; the AGARD/Stech–Payne spinal model).

δ̈ + 2ζω·δ̇ + ω²·δ = z̈_seat with z̈_seat = f_seat,z − g, δ(0) = δ̇(0) = 0,
ω = 52.9 rad/s, ζ = 0.224; DRI = ω²·max(δ)/g. The update is exact for a drive linear between
samples (first-order hold through the matrix exponential), so the result does not depend on the
sample rate; :class:`DRIFilter` is the streaming form and :func:`dri` loops it.
"""

import json
import math
import os
from pathlib import Path

import numpy as np

from ..model.segments import G

OMEGA, ZETA = 52.9, 0.224
_DISCRETE: dict = {}       # (ω, ζ, dt in ps) -> the discrete update (DRIFilter._discrete)


class DRIFilter:
    """Streaming DRI: ``step(t, f_seat_z)`` per sample; ``value`` = DRI so far (≥ 0 means
    the running max of ω²δ/g)."""

    def __init__(self, omega: float = OMEGA, zeta: float = ZETA):
        self.omega, self.zeta = omega, zeta
        self._cache = _DISCRETE
        self.reset()

    def reset(self):
        self._x = (0.0, 0.0)
        self._t = self._u = None
        self.delta_max = 0.0

    @property
    def value(self) -> float:
        return self.omega ** 2 * self.delta_max / G

    @property
    def delta(self) -> float:
        """δ now (m, signed: + compression); injury.brinkley reads it per axis."""
        return self._x[0]

    def _discrete(self, dt):
        # shared by every filter of the same (ω, ζ): the matrix exponential took ~20 ms here,
        # so a new filter (a node's model rebuilt, the three Brinkley axes) reuses the updates
        # a warm-up or an earlier filter computed
        key = (self.omega, self.zeta, round(dt * 1e12))
        m = self._cache.get(key)
        if m is None:
            exact = repr((self.omega, self.zeta, dt))      # the stored one: this very dt
            m = _stored().get(exact) or _store(exact, _exact_update(self.omega, self.zeta, dt))
            if len(self._cache) < 256:
                self._cache[key] = m
        return m

    def step(self, t: float, f_seat_z: float) -> float:
        u = f_seat_z - G
        if self._t is not None:
            dt = t - self._t
            if dt > 0.0:
                p00, p01, p10, p11, g0, g1, h0, h1 = self._discrete(dt)
                du = u - self._u
                x0, x1 = self._x
                self._x = (p00 * x0 + p01 * x1 + g0 * self._u + h0 * du,
                           p10 * x0 + p11 * x1 + g1 * self._u + h1 * du)
                if self._x[0] > self.delta_max:
                    self.delta_max = self._x[0]
        self._t, self._u = t, u
        return self.value


def _exact_update(w, z, dt) -> tuple:
    """(Φ row-major, G0, G1) of the first-order hold over ``dt``, from one matrix exponential
    (scipy's expm: imported here, 0.4-0.8 s, only when the update is not stored)."""
    from scipy.linalg import expm
    A = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
    # augmented state (x, u, u̇): exact for u linear over the interval
    big = np.zeros((4, 4))
    big[:2, :2], big[1, 2], big[2, 3] = A, 1.0, 1.0
    E = expm(big * dt)
    Phi, G0, G1 = E[:2, :2], E[:2, 2], E[:2, 3] / dt
    # Python floats (the same values): NumPy scalars made every step's arithmetic slower
    return tuple(float(v) for v in (*Phi.ravel(), *G0, *G1))


# The updates computed before, by content: (ω, ζ, dt) and the scipy that computed them
# (its version file's size and time stamp), in __pycache__ next to this module; a read-only
# or missing file only means recomputing. JSON floats round-trip exactly (repr).
_STORE = Path(__file__).with_name("__pycache__") / "dri_updates.json"
_STORED: dict = {}


def _scipy_stamp() -> str:
    import importlib.util
    try:
        spec = importlib.util.find_spec("scipy")
        st = (Path(spec.origin).with_name("version.py")).stat()
        return f"{st.st_size}:{st.st_mtime_ns}"
    except (AttributeError, OSError, TypeError, ValueError):
        return "unknown"


def _stored() -> dict:
    if not _STORED:
        _STORED["stamp"] = stamp = _scipy_stamp()
        try:
            doc = json.loads(_STORE.read_text())
            if doc.get("scipy") == stamp:
                _STORED.update({k: tuple(v) for k, v in doc["updates"].items()})
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            pass
    return _STORED


def _store(key: str, m: tuple) -> tuple:
    got = _stored()
    got[key] = m
    updates = {k: v for k, v in got.items() if k != "stamp"}
    if len(updates) <= 256:
        try:
            _STORE.parent.mkdir(exist_ok=True)
            tmp = _STORE.with_suffix(f".{os.getpid()}.tmp")      # then one atomic rename
            tmp.write_text(json.dumps({"scipy": got["stamp"], "updates": updates}))
            tmp.replace(_STORE)
        except OSError:
            pass
    return m


def dri(t, f_seat_z, omega: float = OMEGA, zeta: float = ZETA):
    """DRI of a seat record: t (s), f_seat_z specific force (m/s², +g at rest upright).

    Returns (DRI, time of max δ in s, δ(t) array in m, running DRI array).
    """
    filt = DRIFilter(omega, zeta)
    t, f = np.asarray(t, float), np.asarray(f_seat_z, float)
    delta = _uniform(filt, t, f)
    if delta is None:
        delta, running = np.empty(len(t)), np.empty(len(t))
        for k, (tk, fk) in enumerate(zip(t.tolist(), f.tolist())):
            running[k] = filt.step(tk, fk)
            delta[k] = filt._x[0]
    else:
        running = omega ** 2 * np.maximum.accumulate(np.maximum(delta, 0.0)) / G
        filt.delta_max = max(float(delta.max()), 0.0)
    k = int(np.argmax(delta))
    return filt.value, float(t[k]), delta, running


def _uniform(filt, t, f):
    """δ(t) of the streaming filter in one pass when every interval has the same discrete
    update (one sample rate): x_{k+1} = Φ x_k + G0 u_k + G1 Δu_k solved in Φ's eigenbasis
    with a first-order recursive filter per mode (equal to the loop to rounding)."""
    if len(t) < 3:
        return None
    dt = np.diff(t)
    keys = np.round(dt * 1e12)
    if not (dt > 0).all() or (keys != keys[0]).any():
        return None
    p00, p01, p10, p11, g0, g1, h0, h1 = filt._discrete(float(dt[0]))
    lam, V = np.linalg.eig(np.array([[p00, p01], [p10, p11]]))
    if abs(lam[0] - lam[1]) < 1e-9:
        return None                      # a repeated mode: no eigenbasis, use the loop
    u = f - G
    du = np.diff(u)
    b = np.stack([g0 * u[:-1] + h0 * du, g1 * u[:-1] + h1 * du])      # 2 × (N − 1)
    c = np.linalg.solve(V, b.astype(complex))
    y = np.zeros((2, len(t)), complex)
    for i in range(2):
        y[i, 1:] = _first_order(lam[i], c[i])
    return (V @ y)[0].real


def _first_order(lam, c, block=128):
    """y_k = λ·y_{k−1} + c_{k−1}, y_0 = 0 (k = 1..N), |λ| < 1: within a block of ``block``
    samples y = λ^k·cumsum(c_j·λ^−j) (λ^−block stays small, so no loss of precision), the
    state carried from block to block."""
    n = len(c)
    out = np.empty(n, complex)
    p = lam ** np.arange(block + 1)                 # λ^0 .. λ^block
    inv = 1.0 / p[:-1]
    y = 0.0
    for a in range(0, n, block):
        cb = c[a:a + block]
        m = len(cb)
        # y_{a+k+1} = λ^{k+1}·y_a + Σ_{j≤k} λ^{k−j}·c_{a+j}
        out[a:a + m] = p[1:m + 1] * y + p[:m] * np.cumsum(cb * inv[:m])
        y = out[a + m - 1]
    return out


def dri_step_theory(zeta: float = ZETA) -> float:
    """DRI of a 1 G step: 1 + exp(−ζπ/√(1−ζ²)) (peak overshoot of a 2nd-order system)."""
    return 1.0 + math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
