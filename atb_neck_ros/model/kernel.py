"""Compiled kernel: the chain's equations (``model.chain``), the library's force laws (each
effect module's ``law``, ``effects.pitch_joint.atb_torque``, ``seat_coupling``'s filter) and
RK4 compiled together (numba), for :func:`~atb_neck_ros.model.simulator.simulate` and the
node's streaming step on library models.

Nothing physical is written here: the functions it compiles are the ones the Python path
calls (``chain.accelerations``, ``chain.output_row``, the effects' laws), over a flat parameter
vector packed by :func:`pack`. Any effect the kernel does not pack (a plugin, a changed
library entry: checked by identity) or a model hook it does not implement sends ``simulate``
back to the Python path, as does a missing numba.

Compiled code is cached on disk (numba ``cache=True``, next to this file, else numba's user
cache directory), keyed by the sources it compiles (numba checks only this file's stamp); with
no writable cache location it is compiled in memory once per process.
"""

from __future__ import annotations

import math

import numpy as np

from . import chain as chain_module
from .chain import FREE0, FREE1, FREE2, accelerations, chain, output_row, pack_chain, solve
from .effects import (active_muscle, chin_chest, extensor_reflex, flexion_hysteresis,
                      head_pitch, helmet_mass, neck_pitch, pitch_joint, seat_coupling,
                      slip_hardening, slip_joint, slip_quadratic_damping)
from .effects.active_muscle import activation, law as muscle_law
from .effects.chin_chest import law as chin_law
from .effects.extensor_reflex import law as reflex_law
from .effects.flexion_hysteresis import law as hysteresis_law
from .effects.pitch_joint import atb_torque, stop_torque
from .effects.seat_coupling import rate as seat_rate, rest as seat_rest, torso_z as seat_torso_z
from .effects.slip_hardening import law as hardening_law
from .effects.slip_joint import law as slip_law
from .effects.slip_quadratic_damping import law as damping_law
from .equilibrium import full_coordinates, static_equilibrium, tolerance
from .jit import load_numba
from .segments import G

# The library effects this kernel implements, by identity (a plugin reusing a name is not one)
KNOWN = {m.EFFECT.name: m.EFFECT for m in (
    slip_joint, slip_hardening, slip_quadratic_damping, neck_pitch, head_pitch, active_muscle,
    seat_coupling, helmet_mass, chin_chest, flexion_hysteresis, extensor_reflex)}
# the modules whose functions are compiled in: their sources key the on-disk cache
COMPILED_MODULES = (pitch_joint, chain_module, slip_joint, slip_hardening,
                    slip_quadratic_damping, active_muscle, seat_coupling, chin_chest,
                    flexion_hysteresis, extensor_reflex)

# Layout of the flat parameter vector after the chain's block (chain.MN .. chain.FREE2)
(K1, C1, K2, C2, MUSCLE, T_DELAY, TAU, K_M, C_M) = range(15, 24)   # slip laws, muscle
P1, P2 = 24, 33                 # pitch blocks at C7-T1, OC: S1..S5 V1..V3 θ0
FILT, OMEGA, ZETA, THRESHOLD, H_MAX = 42, 43, 44, 45, 46   # P[H_MAX]: spec.max_step (s)
CHIN, PHI_C, K_C, C_C = 47, 48, 49, 50    # chin_chest: 1.0 = present, its params in order
HYST, PHI_H, K_H, R_U = 51, 52, 53, 54    # flexion_hysteresis, the same
REFLEX, E_DELAY, E_TAU, K_E, C_E = 55, 56, 57, 58, 59     # extensor_reflex, the same
N_PARAMS = 60
N_STATE = 9                     # q0 q1 q2 q̇0 q̇1 q̇2 u u̇ β (locked coordinates stay at 0)
N_OUT = 24                      # = len(OUTPUT_FIELDS)
PITCH_KEYS = ("S1", "S2", "S3", "S4", "S5", "V1", "V2", "V3")

_RUN = None                     # the compiled kernel, built on first use
_NUMBA = None                   # None: not tried yet; False: unavailable


def supports(model) -> bool:
    """Whether the compiled kernel implements every effect of ``model`` (else: Python path)."""
    from .effects import REGISTRY
    for name in model.spec.effects:
        eff = KNOWN.get(name)
        if eff is None or REGISTRY.get(name) is not eff:
            return False
    # a model carrying hooks beyond the builder's (e.g. a sensor stage) is not ours to run
    extra = set(getattr(model, "__dataclass_fields__", {})) - {
        "spec", "segments", "free", "terms", "drive_filter"}
    if any(getattr(model, k, None) for k in extra):
        return False
    return _kernel() is not None


def pack(model) -> np.ndarray:
    """The flat parameter vector of a library model."""
    P = np.zeros(N_PARAMS)
    eff = model.spec.effects
    P[:FREE2 + 1] = pack_chain(model.segments, model.free)
    g = lambda name, key: eff.get(name, {}).get(key, 0.0)   # noqa: E731 - absent: 0
    P[K1], P[C1] = g("slip_joint", "k1"), g("slip_joint", "c1")
    P[K2], P[C2] = g("slip_hardening", "k2"), g("slip_quadratic_damping", "c2")
    if "active_muscle" in eff:
        m = eff["active_muscle"]
        P[MUSCLE], P[T_DELAY], P[TAU], P[K_M], P[C_M] = 1.0, m["t_delay"], m["tau"], \
            m["K_m"], m["C_m"]
    for base, name in ((P1, "neck_pitch"), (P2, "head_pitch")):
        if name in eff:
            p = eff[name]
            P[base:base + 8] = [p[k] for k in PITCH_KEYS]
            P[base + 8] = p.get("theta0", 0.0)      # neutral angle (0 when not a parameter)
        else:
            P[base + 7] = 1.0                       # V3 > 0 keeps the unused law finite
    if "seat_coupling" in eff:
        P[FILT], P[OMEGA], P[ZETA] = 1.0, eff["seat_coupling"]["omega"], \
            eff["seat_coupling"]["zeta"]
    for flag, name in ((CHIN, "chin_chest"), (HYST, "flexion_hysteresis"),
                       (REFLEX, "extensor_reflex")):
        if name in eff:                             # a flag, then the law's parameters
            n = len(KNOWN[name].params)
            P[flag:flag + 1 + n] = [1.0, *(eff[name][q.name] for q in KNOWN[name].params)]
    P[THRESHOLD], P[H_MAX] = model.spec.onset_threshold, model.spec.max_step
    return P


def equilibrium(model, t, fx, fz):
    """The static equilibrium's free coordinates (q0, q1, q2; locked ones 0) under the first
    drive sample, or None when the Newton solve does not reach a stable root (the caller
    then uses equilibrium.static_equilibrium: hybr from q = 0, else the relaxation)."""
    q = np.zeros(3)
    tol = tolerance(fx, fz)                         # the Python path's acceptance
    ok = _kernel()[1](pack(model), float(fx), float(fz), float(t), tol, q)
    return tuple(q.tolist()) if ok else None


def run(model, t, f, x0, t_on, w=None):
    """Integrate from the initial state ``x0`` (N_STATE values) at sample 0; ``w`` the drive's
    pitch rate (rad/s, None: 0).

    Returns (rows N×N_OUT in OUTPUT_FIELDS order, t_on or None). Raises ValueError where the
    Python path would (stamps not increasing)."""
    kern = _kernel()[0]
    t = np.ascontiguousarray(t, float)
    f = np.ascontiguousarray(f, float)
    w = np.zeros(len(t)) if w is None else np.ascontiguousarray(w, float)
    out = np.empty((len(t), N_OUT))
    status, t_on = kern(t, f, w, np.asarray(x0, float), np.nan if t_on is None else t_on,
                        pack(model), out)
    if status > 0:
        raise ValueError(f"drive stamps must increase (got {t[status]!r} after "
                         f"{t[status - 1]!r})")
    return out, (None if math.isnan(t_on) else float(t_on))


def initial_state(model, t, fx, fy, fz):
    """(the N_STATE-value state at static equilibrium under the first drive sample, t_on or
    None): the kernel's Newton solve, else equilibrium.static_equilibrium (hybr,
    relaxation)."""
    filt = tuple(model.drive_filter.init(fx, fz)) if model.drive_filter else (0.0, 0.0)
    q = equilibrium(model, t, fx, fz)
    if q is None:                       # no stable Newton root: hybr, else the relaxation
        q = full_coordinates(model, static_equilibrium(model, t, fx, fz))
    t_on = t if math.sqrt(fx * fx + fy * fy + fz * fz) > model.spec.onset_threshold else None
    return tuple(q) + (0.0, 0.0, 0.0) + filt + (0.0,), t_on


class Stepper:
    """Simulator.body_step's streaming API on the compiled step (the node's path for library
    models: a compiled sample costs a few µs against ≈ 0.1–0.2 ms in Python here)."""

    def __init__(self, model):
        self.model, self.P = model, pack(model)
        self._step = _kernel()[2]
        self.work, self.row = np.empty((5, N_STATE)), np.empty(N_OUT)
        self.reset()

    def reset(self):
        self.x, self.t_on, self._last = None, None, None

    def body_step(self, t, fx, fy, fz, wy=0.0) -> tuple:
        if self.x is None:
            x0, self.t_on = initial_state(self.model, t, fx, fy, fz)
            self.x, self.u0 = np.array(x0), x0[6]
            _kernel()[0](np.array([t]), np.array([[fx, fy, fz]]), np.array([wy]), self.x,
                         np.nan if self.t_on is None else self.t_on, self.P,
                         self.row.reshape(1, -1))                       # row 0 only
        else:
            t0, fx0, fz0, w0, m0 = self._last
            if not t - t0 > 0.0:
                raise ValueError(f"drive stamps must increase (got {t!r} after {t0!r})")
            t_on = self._step(self.P, self.x, t0, fx0, fz0, w0, m0, t, fx, fy, fz, wy,
                              np.nan if self.t_on is None else self.t_on, self.u0,
                              self.work, self.row)
            self.t_on = None if math.isnan(t_on) else t_on
        self._last = (t, fx, fz, wy, math.sqrt(fx * fx + fy * fy + fz * fz))
        return tuple(self.row.tolist())


def _kernel():
    global _RUN, _NUMBA
    if _RUN is None and _NUMBA is not False:
        numba = load_numba()
        _NUMBA = numba is not None
        if numba is None:
            return None
        _RUN = _compile(numba)
    return _RUN


def _dependency_stamp() -> str:
    """Hash of the sources compiled into the kernel from other modules: numba's cache checks
    only this file's time stamp, so a changed law or chain must invalidate it here."""
    import hashlib
    import inspect
    text = "".join(inspect.getsource(m) for m in COMPILED_MODULES)
    return hashlib.sha256(text.encode()).hexdigest()


def _compile(numba):
    from pathlib import Path

    from numba.extending import register_jitable
    # helpers compile into the kernel's one library (one cache entry to load): registered
    # as jitable (register_jitable returns the function itself, so the Python path calls
    # the very same objects), the chain's functions among them
    import inspect
    for name in CHAIN_FUNCTIONS:
        register_jitable(getattr(chain_module, name))
    for name, fn in _PY.items():
        if name not in ("simulate_kernel", "equilibrium_kernel"):
            globals()[name] = register_jitable(fn)      # step_kernel too: simulate's body
    if "theta0" in inspect.signature(atb_torque).parameters:
        globals()["pitch"] = globals()["pitch_theta0"]
    stamp = _dependency_stamp()
    out = []
    for name in ("simulate_kernel", "equilibrium_kernel", "step_kernel"):
        try:
            fn = numba.njit(cache=True, error_model="numpy")(_PY[name])
            mark = Path(fn._cache._cache_path) / f"{name}.deps"
            if not mark.is_file() or mark.read_text() != stamp:
                fn._cache.flush()               # compiled against another law or chain
                mark.write_text(stamp)
        except (RuntimeError, OSError, AttributeError):
            # no writable cache location (or not numba's layout): compile in memory
            fn = numba.njit(cache=False, error_model="numpy")(_PY[name])
        out.append(fn)
    return tuple(out)


# ---- the kernel (numba-compilable Python; helpers are looked up as module globals) -------

def pitch(P, base, th, om):
    """effects.pitch_joint.atb_torque itself (compiled), at θ − θ0."""
    return atb_torque(th - P[base + 8], om, P[base], P[base + 1], P[base + 2], P[base + 3],
                      P[base + 4], P[base + 5], P[base + 6], P[base + 7])


def pitch_theta0(P, base, th, om):
    """The same where the law takes the neutral angle θ0 itself (its last argument)."""
    return atb_torque(th, om, P[base], P[base + 1], P[base + 2], P[base + 3], P[base + 4],
                      P[base + 5], P[base + 6], P[base + 7], P[base + 8])


def slip_force(P, s, v, t, t_on):
    """The slip effects' laws (their modules' ``law``), registry order; absent ones add 0."""
    Q = 0.0
    Q += slip_law(s, v, P[K1], P[C1])
    Q += hardening_law(s, P[K2])
    Q += damping_law(v, P[C2])
    if P[MUSCLE] > 0.0:
        a = activation(t, t_on, P[T_DELAY], P[TAU])
        if a != 0.0:
            Q += muscle_law(s, v, a, P[K_M], P[C_M])
    return Q


def flexion_force(P, phi, phi_rate, t, t_on):
    """The laws on the total flexion φ = θ1 + θ2 (their modules' ``law``), registry order."""
    Q = 0.0
    if P[CHIN] > 0.0:
        Q += chin_law(phi, phi_rate, P[PHI_C], P[K_C], P[C_C])
    if P[HYST] > 0.0:
        Q += hysteresis_law(phi, phi_rate, P[PHI_H], P[K_H], P[R_U])
    if P[REFLEX] > 0.0:
        Q += reflex_law(phi, phi_rate, activation(t, t_on, P[E_DELAY], P[E_TAU]), P[K_E],
                        P[C_E])
    return Q


def joint(P, q0, q1, q2, v0, v1, v2, t, t_on):
    """Q_joint of the library's laws on the free coordinates; a moment on φ = θ1 + θ2 on
    both pitch coordinates (as ``model.joint_forces``)."""
    Q0 = slip_force(P, q0, v0, t, t_on) if P[FREE0] > 0.0 else 0.0
    Q1 = pitch(P, P1, q1, v1) if P[FREE1] > 0.0 else 0.0
    Q2 = pitch(P, P2, q2, v2) if P[FREE2] > 0.0 else 0.0
    if P[CHIN] > 0.0 or P[HYST] > 0.0 or P[REFLEX] > 0.0:
        Qf = flexion_force(P, q1 + q2, v1 + v2, t, t_on)
        Q1, Q2 = Q1 + Qf, Q2 + Qf
    return Q0, Q1, Q2


def torso(P, x, fx, fz):
    """seat_coupling's torso specific force (f_T = f_drive without it)."""
    if P[FILT] > 0.0:
        return fx, seat_torso_z(x[6], x[7], P[OMEGA], P[ZETA])
    return fx, fz


def rate(P, x, t, fx, fz, om, omd, t_on, dx):
    """d state/dt (N_STATE layout) under the drive (f, Ω, Ω̇) at time t."""
    fTx, fTz = torso(P, x, fx, fz)
    Q0, Q1, Q2 = joint(P, x[0], x[1], x[2], x[3], x[4], x[5], t, t_on)
    r = accelerations(P, x[0], x[1], x[2], x[3], x[4], x[5], fTx, fTz, om, omd, Q0, Q1, Q2)
    dx[0], dx[1], dx[2] = x[3], x[4], x[5]
    dx[3], dx[4], dx[5] = r[0], r[1], r[2]
    if P[FILT] > 0.0:
        dx[6], dx[7] = seat_rate(x[6], x[7], fz, P[OMEGA], P[ZETA])
    else:
        dx[6], dx[7] = 0.0, 0.0
    dx[8] = om


def outputs(P, t, x, fx, fz, om, omd, t_on, u0, row):
    """Simulator's output row (OUTPUT_FIELDS order): chain.output_row at this state."""
    fTx, fTz = torso(P, x, fx, fz)
    Q0, Q1, Q2 = joint(P, x[0], x[1], x[2], x[3], x[4], x[5], t, t_on)
    act = activation(t, t_on, P[T_DELAY], P[TAU]) if P[MUSCLE] > 0.0 else 0.0
    output_row(P, t, x[0], x[1], x[2], x[3], x[4], x[5], fTx, fTz, om, omd, x[8], Q0, Q1,
               Q2, u0 - x[6] if P[FILT] > 0.0 else 0.0, act, row)


def step_kernel(P, x, t0, fx0, fz0, om0, m_prev, t1, fx1, fy1, fz1, om1, t_on, u0, work,
                row):
    """One drive sample, as Simulator.body_step: the onset (interpolated where |f| crosses
    the threshold between samples), RK4 substeps from t0 to t1 on the drive (f and Ω)
    interpolated linearly (``x`` advanced in place; ``work``: 5×N_STATE scratch), the output
    row into ``row``. Returns t_on (NaN before the onset). The caller checks t1 > t0."""
    dt = t1 - t0
    mag = math.sqrt(fx1 * fx1 + fy1 * fy1 + fz1 * fz1)
    if math.isnan(t_on) and mag > P[THRESHOLD]:
        t_on = t0 + dt * (P[THRESHOLD] - m_prev) / (mag - m_prev)
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    n = max(1, math.ceil(dt / P[H_MAX] - 1e-9))
    h = dt / n
    gx, gz, omd = (fx1 - fx0) / dt, (fz1 - fz0) / dt, (om1 - om0) / dt
    for k in range(n):
        ta = k * h
        tm, tb = ta + 0.5 * h, ta + h
        rate(P, x, t0 + ta, fx0 + gx * ta, fz0 + gz * ta, om0 + omd * ta, omd, t_on, k1)
        for j in range(N_STATE):
            xt[j] = x[j] + 0.5 * h * k1[j]
        rate(P, xt, t0 + tm, fx0 + gx * tm, fz0 + gz * tm, om0 + omd * tm, omd, t_on, k2)
        for j in range(N_STATE):
            xt[j] = x[j] + 0.5 * h * k2[j]
        rate(P, xt, t0 + tm, fx0 + gx * tm, fz0 + gz * tm, om0 + omd * tm, omd, t_on, k3)
        for j in range(N_STATE):
            xt[j] = x[j] + h * k3[j]
        rate(P, xt, t0 + tb, fx0 + gx * tb, fz0 + gz * tb, om0 + omd * tb, omd, t_on, k4)
        h6 = h / 6.0
        for j in range(N_STATE):
            x[j] = x[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    outputs(P, t1, x, fx1, fz1, om1, omd, t_on, u0, row)
    return t_on


def simulate_kernel(t, f, w, x0, t_on, P, out):
    """Simulator.step over every sample (step_kernel per sample; ``w`` the drive's pitch
    rate, rad/s). Returns (0 or the index of a non-increasing stamp, t_on or NaN). A
    non-finite state fills the remaining rows with NaN (the fits score them as rejected)."""
    x = x0.copy()
    u0 = x0[6]
    work = np.empty((5, N_STATE))
    outputs(P, t[0], x, f[0, 0], f[0, 2], w[0], 0.0, t_on, u0, out[0])
    m_prev = math.sqrt(f[0, 0] ** 2 + f[0, 1] ** 2 + f[0, 2] ** 2)
    for i in range(1, len(t)):
        if not t[i] - t[i - 1] > 0.0:
            return i, t_on
        t_on = step_kernel(P, x, t[i - 1], f[i - 1, 0], f[i - 1, 2], w[i - 1], m_prev, t[i],
                           f[i, 0], f[i, 1], f[i, 2], w[i], t_on, u0, work, out[i])
        m_prev = math.sqrt(f[i, 0] ** 2 + f[i, 1] ** 2 + f[i, 2] ** 2)
        finite = True
        for j in range(N_STATE):
            if not math.isfinite(x[j]):
                finite = False
        if not finite:
            out[i:, :] = np.nan
            return 0, t_on
    return 0, t_on


def static_residual(P, q0, q1, q2, fx, fz, t):
    """Generalised force at rest (q̇ = 0) under the drive (fx, fz): g + Q_joint, as
    equilibrium.static_equilibrium's residual (no onset yet)."""
    fTx, fTz = fx, fz
    if P[FILT] > 0.0:                       # the filter at rest: seat_coupling's rest state
        fTz = seat_torso_z(seat_rest(fz, P[OMEGA]), 0.0, P[OMEGA], P[ZETA])
    r = chain(P, q1, q2, 0.0, 0.0, fTx, fTz)
    Q0, Q1, Q2 = joint(P, q0, q1, q2, 0.0, 0.0, 0.0, t, np.nan)
    return r[9] + Q0, r[10] + Q1, r[11] + Q2


def equilibrium_kernel(P, fx, fz, t, tol, q):
    """Newton from q = 0 on the static residual (central-difference Jacobian, symmetrised:
    the stiffness of a potential). Writes the root into ``q`` and returns True when it
    converged to |residual| < tol at a statically stable posture (−∂Q/∂q positive
    definite); False leaves the general path (hybr, relaxation) to it."""
    q[0], q[1], q[2] = 0.0, 0.0, 0.0
    free = (P[FREE0] > 0.0, P[FREE1] > 0.0, P[FREE2] > 0.0)
    hstep = 1e-6
    for it in range(60):
        r = static_residual(P, q[0], q[1], q[2], fx, fz, t)
        K = np.zeros((3, 3))               # stiffness −∂(g + Q)/∂q on the free block
        for j in range(3):
            if not free[j]:
                continue
            qp, qm = q.copy(), q.copy()
            qp[j] += hstep
            qm[j] -= hstep
            rp = static_residual(P, qp[0], qp[1], qp[2], fx, fz, t)
            rm = static_residual(P, qm[0], qm[1], qm[2], fx, fz, t)
            for i in range(3):
                K[i, j] = -(rp[i] - rm[i]) / (2.0 * hstep)
        for i in range(3):
            for j in range(3):
                if not (free[i] and free[j]):
                    K[i, j] = 1.0 if i == j else 0.0
        S00, S01, S02 = K[0, 0], 0.5 * (K[0, 1] + K[1, 0]), 0.5 * (K[0, 2] + K[2, 0])
        S11, S12, S22 = K[1, 1], 0.5 * (K[1, 2] + K[2, 1]), K[2, 2]
        # positive definite (Sylvester) on the free block, locked rows being identity
        if not (S00 > 0.0 and S00 * S11 - S01 * S01 > 0.0 and
                S00 * (S11 * S22 - S12 * S12) - S01 * (S01 * S22 - S12 * S02)
                + S02 * (S01 * S12 - S11 * S02) > 0.0):
            return False
        worst = 0.0
        for i in range(3):
            if free[i]:
                worst = max(worst, abs(r[i]))
        if worst < tol * 1e-6:
            return True
        d0, d1, d2 = solve(P, S00, S01, S02, S11, S12, S22, r[0], r[1], r[2])
        q[0] += d0
        q[1] += d1
        q[2] += d2
        if not (math.isfinite(q[0]) and math.isfinite(q[1]) and math.isfinite(q[2])):
            return False
        if abs(d0) + abs(d1) + abs(d2) < 1e-15 * (1.0 + abs(q[0]) + abs(q[1]) + abs(q[2])):
            r = static_residual(P, q[0], q[1], q[2], fx, fz, t)
            worst = 0.0
            for i in range(3):
                if free[i]:
                    worst = max(worst, abs(r[i]))
            return worst < tol
    return False


CHAIN_FUNCTIONS = ("chain", "frame_acceleration", "frame_forces", "solve", "accelerations",
                   "output_row")
_PY = {name: globals()[name] for name in (
    "stop_torque", "atb_torque", "pitch", "pitch_theta0", "slip_law", "hardening_law",
    "damping_law", "muscle_law", "activation", "chin_law", "hysteresis_law", "reflex_law",
    "flexion_force", "seat_rate", "seat_rest", "seat_torso_z", "slip_force",
    "joint", "torso", "rate", "outputs", "static_residual", "equilibrium_kernel",
    "step_kernel", "simulate_kernel")}


def warm() -> bool:
    """Compile (or load) every kernel function once on a library model (every effect the
    kernel knows, at its typical values), so the numba cache is filled at install time
    (scripts/venv) rather than in a user's first command or the node's start-up. False when
    numba is unavailable."""
    from .model import ModelSpec, build
    if _kernel() is None:
        return False
    model = build(ModelSpec({name: eff.typical() for name, eff in KNOWN.items()}))
    t = np.arange(3) * 1e-3
    f = np.tile([0.0, 0.0, G], (3, 1))
    x0, t_on = initial_state(model, 0.0, 0.0, 0.0, G)
    run(model, t, f, x0, t_on)
    st = Stepper(model)
    for tk, fk in zip(t.tolist(), f.tolist()):
        st.body_step(tk, *fk)
    return True


if __name__ == "__main__":
    import time as _time
    _tic = _time.perf_counter()
    print(f"compiled kernel {'ready' if warm() else 'unavailable (no numba)'} "
          f"({_time.perf_counter() - _tic:.1f} s)")
