"""The initial state: static equilibrium under the first drive sample (q̇ = 0).

A root solve (MINPACK hybr) of the generalised force at rest, g(q) + Q_joint(q) = 0, from
q = 0; free fall gives q = 0. Where that solve finds no root, or only an unstable one (zero
joint stiffness, thesis model i: the balanced posture), our reading is a gradient-flow
relaxation from q ≈ 0 to a stable equilibrium (for model i at 1 G: the head sagged onto its
stops), polished by the same solve. The same equations as the step (``chain.chain``,
``model.joint_forces``, the drive filter at rest), so the compiled path and the Python path
start from this one posture when the compiled Newton solve does not converge.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .chain import chain, pack_chain

M_TOTAL_HINT = 7.0   # kg, mobility scale of the slip in the equilibrium relaxation


def tolerance(fx, fz) -> float:
    """Acceptance of a root: |g + Q| below this (N or N·m) for drive (fx, fz) m/s²."""
    return 1e-6 * (1 + abs(fx) + abs(fz))


def static_equilibrium(model, t, fx, fz) -> tuple:
    """The free coordinates at rest under the drive sample (t s, fx, fz m/s²), in the order
    of ``model.free``. UserError when there is none."""
    from .model import joint_forces
    free = model.free
    if not free:
        return ()
    P = tuple(pack_chain(model.segments, free))
    joint = joint_forces(model.terms)
    filt = model.drive_filter
    xf = tuple(filt.init(fx, fz)) if filt else ()

    def residual(qf):
        q = [0.0, 0.0, 0.0]
        for i, v in zip(free, qf):
            q[i] = float(v)
        fTx, fTz = filt.torso(xf, fx, fz) if filt else (fx, fz)
        g = chain(P, q[1], q[2], 0.0, 0.0, fTx, fTz)[9:12]
        Q = joint(q[0], q[1], q[2], 0.0, 0.0, 0.0, t, None)
        return [g[i] + Q[i] for i in free]

    from scipy.integrate import solve_ivp       # here: the batch path rarely needs them
    from scipy.optimize import root
    tol = tolerance(fx, fz)
    sol = root(residual, np.zeros(len(free)), method="hybr")
    if sol.success and np.all(np.abs(residual(sol.x)) < tol) and not is_stable(residual, sol.x):
        sol.success = False     # a balanced, unstable posture (zero stiffness): relax
    if not sol.success or not np.all(np.abs(residual(sol.x)) < tol):
        # No root reachable from q = 0 (e.g. zero joint stiffness, thesis model i, with a
        # forward specific force): relax along the generalised force (a gradient flow of
        # the potential, so it ends in a stable equilibrium), then polish with the solve.
        mobility = 1.0 / np.array([(M_TOTAL_HINT, 0.05, 0.05)[i] for i in free])
        flow = solve_ivp(lambda _, q: mobility * np.array(residual(q)), (0.0, 50.0),
                         np.full(len(free), 1e-4), method="LSODA", rtol=1e-8, atol=1e-10)
        sol = root(residual, flow.y[:, -1], method="hybr")
        if not sol.success or not np.all(np.abs(residual(sol.x)) < tol):
            raise UserError("no static equilibrium found under the first drive sample "
                            f"({fx:.3g}, {fz:.3g}) m/s²: {sol.message}")
    return tuple(float(v) for v in sol.x)


def full_coordinates(model, q_free) -> tuple:
    """(q0, q1, q2) from the free coordinates (locked ones 0)."""
    q = [0.0, 0.0, 0.0]
    for i, v in zip(model.free, q_free):
        q[i] = v
    return tuple(q)


def is_stable(residual, q, h=1e-6) -> bool:
    """Static stability at an equilibrium: the stiffness −∂Q/∂q is positive definite."""
    n = len(q)
    J = np.empty((n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = h
        J[:, j] = (np.array(residual(q + dq)) - np.array(residual(q - dq))) / (2 * h)
    return bool(np.all(np.linalg.eigvalsh(-0.5 * (J + J.T)) > 0.0))
