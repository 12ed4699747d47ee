"""slip_quadratic_damping: velocity-squared axial damping, −c2·ṡ·|ṡ| (App. B eq A2-2, ASD(5))."""

from .base import SLIP, Effect, Param


def law(s_rate, c2):
    """Q_s (N) at slip rate ṡ (m/s): the one definition (the kernel compiles it)."""
    return -c2 * s_rate * abs(s_rate)


def _force(p):
    c2 = p["c2"]
    return SLIP, lambda s, s_rate, t, t_on: law(s_rate, c2)


EFFECT = Effect(
    name="slip_quadratic_damping",
    summary="velocity-squared axial neck damping",
    reference="thesis App. B eq A2-2, FD = DV·(B1 + B2·|DV|), ASD(5)",
    absent="c2 = 0",
    params=(Param("c2", "N·s²/m²", 500.0, 0.0, 5000.0, "quadratic axial damping"),),
    requires=("slip_joint",),
    force=_force,
)
