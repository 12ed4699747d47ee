"""active_muscle: neck muscle activation after onset stiffens and damps the slip.

a(t) = 0 for t < t_on + t_delay, else 1 − exp(−(t − t_on − t_delay)/tau); the slip gains
−a(t)·(K_m·s + C_m·ṡ) (docs/design.md §4.2). Evidence: thesis ch. 6, "active muscle contraction initiated
by the test subject at about 30 ms"; muscle needs ≥ 10 ms to start contracting (§4.1).
"""

import math

from .base import SLIP, Effect, Param


def activation(t, t_on, t_delay, tau):
    """Muscle activation a(t) in [0, 1); 0 before onset is known (t_on None or NaN)."""
    if t_on is None or t_on != t_on:
        return 0.0
    x = t - t_on - t_delay
    return 0.0 if x <= 0.0 else 1.0 - math.exp(-x / tau)


def law(s, s_rate, a, K_m, C_m):
    """Q_s (N) at slip s (m), rate ṡ (m/s) and activation a: the one definition (compiled
    by the kernel too)."""
    return -a * (K_m * s + C_m * s_rate) if a != 0.0 else 0.0


def _force(p):
    t_delay, tau, K_m, C_m = p["t_delay"], p["tau"], p["K_m"], p["C_m"]

    def term(s, s_rate, t, t_on):
        return law(s, s_rate, activation(t, t_on, t_delay, tau), K_m, C_m)

    return SLIP, term


EFFECT = Effect(
    name="active_muscle",
    summary="neck muscle activation after onset stiffens and damps the slip",
    reference="thesis §4.1 (≥ 10 ms to contract), ch. 6 (contraction apparent from ≈30 ms)",
    absent="a ≡ 0",
    params=(
        Param("t_delay", "s", 0.030, 0.010, 0.150, "delay from onset to activation"),
        Param("tau", "s", 0.020, 0.005, 0.100, "activation time constant"),
        Param("K_m", "N/m", 1e4, 0.0, 5e4, "added axial stiffness when fully active"),
        Param("C_m", "N·s/m", 200.0, 0.0, 1000.0, "added axial damping when fully active"),
    ),
    requires=("slip_joint",),
    force=_force,
)
