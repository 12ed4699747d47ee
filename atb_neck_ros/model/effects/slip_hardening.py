"""slip_hardening: quadratic axial stiffness of the slip joint, −k2·s·|s| (thesis eq 5-9)."""

from .base import SLIP, Effect, Param


def law(s, k2):
    """Q_s (N) at slip s (m): the one definition (the kernel compiles it)."""
    return -k2 * s * abs(s)


def _force(p):
    k2 = p["k2"]
    return SLIP, lambda s, s_rate, t, t_on: law(s, k2)


EFFECT = Effect(
    name="slip_hardening",
    summary="nonlinear (quadratic) axial neck stiffness",
    reference="thesis eq 5-9 (k2|d|d), App. B ASD(3); model (iii) k2 = 100 lbf/in²",
    absent="k2 = 0",
    params=(Param("k2", "N/m²", 689476.0, 0.0, 5e6, "quadratic axial stiffness"),),
    requires=("slip_joint",),
    force=_force,
)
