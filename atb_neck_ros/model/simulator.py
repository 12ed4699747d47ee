"""Initial state, onset detection and fixed-step integration; one step for node and batch.

* Initial state: static equilibrium under the first drive sample (q̇ = 0), root solve
  (MINPACK hybr) from q = 0 (docs/design.md §4), in ``model.equilibrium``.
* Onset t_on: first time the drive specific-force magnitude |f| (all three axes) exceeds
  ``onset_threshold``, linearly interpolated between samples (docs/design.md §4).
* Integration: the drive is linearly interpolated inside each sample interval and integrated
  with classical RK4 in ``ceil(dt / max_step)`` equal substeps (the ATB torque law is
  discontinuous, so no adaptive stepping).

:class:`Simulator` is the streaming API (``reset``, then ``step`` once per drive sample, what the
node calls); :func:`simulate` is the batch API, a loop over the same body step. Measurement
effects (docs/design.md §8.2, ``model.measurement``) act after the body: per step in ``step``, and in
:func:`simulate` as one pass of the same per-step chain over the body's rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from . import measurement
from .chain import accelerations, output_row, pack_chain
from .effects.active_muscle import activation
from .equilibrium import static_equilibrium
from .model import Model, joint_forces

OUTPUT_FIELDS = (
    "t",            # s, drive sample stamp
    "slip",         # m, C7-T1 compression s
    "slip_rate",    # m/s
    "slip_force",   # N, compressive load carried by the C7-T1 joint (+ = compression)
    "theta1", "theta1_rate", "torque1",     # rad, rad/s, N·m (generalised force of joint)
    "theta2", "theta2_rate", "torque2",
    "head_pitch", "head_rate",              # rad, rad/s: the head's, in the seat frame
    "head_fx", "head_fz",                   # m/s², specific force at head IMU point, head frame
    "neck_fx", "neck_fz", "neck_my",        # N, N, N·m: head on neck at OC, head frame
    "torso_fx", "torso_fz",                 # m/s², torso specific force f_T (after filter)
    "head_dx", "head_dz",                   # m, head IMU point displacement rel. torso, torso frame
    "torso_dz",                             # m, torso displacement relative to the seat (up +)
    "activation",                           # 1, muscle activation a(t)
    "torso_pitch",                          # rad, the driven segment's pitch β = ∫Ω dt
)
FIELD = {name: i for i, name in enumerate(OUTPUT_FIELDS)}
# how Simulator and simulate step a model: the compiled kernel where it knows every effect,
# else Python; "python" always Python; "general" the same Python step (one set of equations)
STEPPINGS = ("compiled", "python", "general")


def check_stepping(stepping: str) -> None:
    if stepping not in STEPPINGS:
        raise ValueError(f"stepping {stepping!r}: expected one of {', '.join(STEPPINGS)}")


class Simulator:
    """Streaming model: :meth:`reset`, then :meth:`step` once per drive sample.

    The integrated state is (q0, q1, q2, q̇0, q̇1, q̇2, drive-filter states…, β); the rates are
    ``chain.accelerations`` (the one definition the compiled kernel compiles too) under the
    model's Python force terms, so plugin effects step here."""

    def __init__(self, model: Model, stepping: str = "compiled"):
        check_stepping(stepping)
        self.model = model
        self._stepper = None
        if stepping == "compiled":
            from . import kernel
            if kernel.supports(model):
                self._stepper = kernel.Stepper(model)
        self._P = tuple(pack_chain(model.segments, model.free))
        self._joint = joint_forces(model.terms)
        muscle = model.spec.effects.get("active_muscle")
        self._muscle = (muscle["t_delay"], muscle["tau"]) if muscle else None
        self._sensors = measurement.SensorChain(model.measurements, FIELD)
        self.reset()

    # -- streaming API --------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the state: the next sample re-initialises at static equilibrium."""
        self._x = None
        self._t = self._fx = self._fz = self._w = self._mag = None
        self.t_on = None
        self._sensors.reset()
        if self._stepper is not None:
            self._stepper.reset()

    def step(self, t: float, fx: float, fy: float, fz: float, wy: float = 0.0) -> tuple:
        """Advance to drive sample (t s, specific force (fx, fy, fz) m/s² and pitch rate wy
        rad/s, both in the driven segment's frame).

        Returns one output row in the order of ``OUTPUT_FIELDS``, the head-IMU channels as the
        sensor reads them (measurement effects applied). The first sample after a reset
        initialises at static equilibrium and returns the state there.
        """
        row = self.body_step(t, fx, fy, fz, wy)
        return self._sensors.step(row) if self._sensors else row

    def body_step(self, t: float, fx: float, fy: float, fz: float, wy: float = 0.0) -> tuple:
        """:meth:`step` without the measurement effects: the body's own motion."""
        if self._stepper is not None:
            row = self._stepper.body_step(t, fx, fy, fz, wy)
            self.t_on = self._stepper.t_on
            return row
        mag = math.sqrt(fx * fx + fy * fy + fz * fz)
        thr = self.model.spec.onset_threshold
        omd = 0.0
        if self._x is None:
            self._x = self._equilibrium(t, fx, fz)
            if mag > thr:
                self.t_on = t
        else:
            t0 = self._t
            dt = t - t0
            if not dt > 0.0:
                raise ValueError(f"drive stamps must increase (got {t!r} after {t0!r})")
            if self.t_on is None and mag > thr:
                m0 = self._mag
                self.t_on = t0 + dt * (thr - m0) / (mag - m0)
            omd = (wy - self._w) / dt
            self._x = self._integrate(t0, dt, self._x, self._fx, self._fz, self._w, fx, fz,
                                      omd)
        self._t, self._fx, self._fz, self._w, self._mag = t, fx, fz, wy, mag
        return self._outputs(t, self._x, fx, fz, wy, omd)

    # -- internals ------------------------------------------------------------------------
    def _torso(self, x, fx, fz):
        filt = self.model.drive_filter
        return filt.torso(x[6:-1], fx, fz) if filt else (fx, fz)

    def _rate(self, t, x, fx, fz, om, omd):
        q0, q1, q2, v0, v1, v2 = x[:6]
        fTx, fTz = self._torso(x, fx, fz)
        Q = self._joint(q0, q1, q2, v0, v1, v2, t, self.t_on)
        a = accelerations(self._P, q0, q1, q2, v0, v1, v2, fTx, fTz, om, omd, *Q)
        filt = self.model.drive_filter
        xf = tuple(filt.rate(x[6:-1], fx, fz)) if filt else ()
        return (v0, v1, v2, a[0], a[1], a[2]) + xf + (om,)

    def _integrate(self, t0, dt, x, fx0, fz0, w0, fx1, fz1, omd):
        """RK4 in ``ceil(dt / max_step)`` equal substeps on the drive (f, Ω) interpolated
        linearly inside the sample interval."""
        n = max(1, math.ceil(dt / self.model.spec.max_step - 1e-9))
        h = dt / n
        rate = self._rate
        gx, gz = (fx1 - fx0) / dt, (fz1 - fz0) / dt
        for k in range(n):
            ta = k * h
            tm, tb = ta + 0.5 * h, ta + h
            k1 = rate(t0 + ta, x, fx0 + gx * ta, fz0 + gz * ta, w0 + omd * ta, omd)
            x2 = tuple(a + 0.5 * h * b for a, b in zip(x, k1))
            k2 = rate(t0 + tm, x2, fx0 + gx * tm, fz0 + gz * tm, w0 + omd * tm, omd)
            x3 = tuple(a + 0.5 * h * b for a, b in zip(x, k2))
            k3 = rate(t0 + tm, x3, fx0 + gx * tm, fz0 + gz * tm, w0 + omd * tm, omd)
            x4 = tuple(a + h * b for a, b in zip(x, k3))
            k4 = rate(t0 + tb, x4, fx0 + gx * tb, fz0 + gz * tb, w0 + omd * tb, omd)
            h6 = h / 6.0
            x = tuple(a + h6 * (b + 2.0 * c + 2.0 * d + e)
                      for a, b, c, d, e in zip(x, k1, k2, k3, k4))
        return x

    def _equilibrium(self, t, fx, fz):
        """The integrated state at static equilibrium (``model.equilibrium``)."""
        model = self.model
        filt = model.drive_filter
        xf = tuple(filt.init(fx, fz)) if filt else ()
        self._u0 = xf[0] if filt else 0.0
        q = [0.0, 0.0, 0.0]
        for i, v in zip(model.free, static_equilibrium(model, t, fx, fz)):
            q[i] = v
        return tuple(q) + (0.0, 0.0, 0.0) + xf + (0.0,)

    def _outputs(self, t, x, fx, fz, om, omd):
        q0, q1, q2, v0, v1, v2 = x[:6]
        fTx, fTz = self._torso(x, fx, fz)
        Q = self._joint(q0, q1, q2, v0, v1, v2, t, self.t_on)
        # ü = f_drive - f_T = a_seat - a_torso, so torso - seat = -(u - u(0))
        torso_dz = self._u0 - x[6] if self.model.drive_filter else 0.0
        act = activation(t, self.t_on, *self._muscle) if self._muscle else 0.0
        row = [0.0] * len(OUTPUT_FIELDS)
        output_row(self._P, t, q0, q1, q2, v0, v1, v2, fTx, fTz, om, omd, x[-1], *Q,
                   torso_dz, act, row)
        return tuple(row)


@dataclass
class Result:
    """Batch output: ``data[:, FIELD[name]]``; attribute access by output name."""

    data: np.ndarray
    t_on: float | None

    def __getattr__(self, name):
        try:
            return self.data[:, FIELD[name]]
        except KeyError:
            raise AttributeError(name) from None


def simulate(model: Model, t: np.ndarray, f: np.ndarray, stepping: str = "compiled",
             pitch_rate: np.ndarray | None = None) -> Result:
    """Batch API: run ``model`` over drive stamps ``t`` (s), specific force ``f`` (N×3, m/s²)
    and pitch rate ``pitch_rate`` (N, rad/s; None: the driven segment does not rotate), both
    in the driven segment's frame (docs/design.md §4).

    Library models run in the compiled kernel (``model/kernel.py``: the same equations,
    tested equal to the general kernel to 1e-12) from the initial state solved here; any
    other model (a plugin effect), or ``stepping`` ``"python"`` / ``"general"`` (as for
    :class:`Simulator`), loops :meth:`Simulator.body_step`, the node's streaming step. The
    measurement effects' per-step chain then runs over the
    rows, so batch and node results are the same numbers.
    """
    from . import kernel
    check_stepping(stepping)
    t = np.asarray(t, float)
    f = np.asarray(f, float)
    if len(t) == 0:
        raise UserError("the drive has no samples")
    w = np.zeros(len(t)) if pitch_rate is None else np.asarray(pitch_rate, float)
    if w.shape != t.shape:
        raise UserError(f"the drive's pitch rate has {w.size} samples for {t.size} stamps")
    if stepping == "compiled" and kernel.supports(model):
        x0, t_on = kernel.initial_state(model, float(t[0]), *(float(v) for v in f[0]))
        out, t_on = kernel.run(model, t, f, x0, t_on, w)
    else:
        sim = Simulator(model, "python")
        out = np.empty((len(t), len(OUTPUT_FIELDS)))
        step = sim.body_step
        for k, (tk, (fx, fy, fz), wk) in enumerate(zip(t.tolist(), f.tolist(), w.tolist())):
            out[k] = step(tk, fx, fy, fz, wk)
        t_on = sim.t_on
    # what the sensors read of the body (docs/design.md §8.2): after the body simulation, kept apart
    if model.measurements:
        measurement.apply(model.measurements, FIELD, out)
    return Result(out, t_on)
