"""slip_joint: axial neck compliance at C7–T1, the thesis's contribution (eqs 5-9, 5-10).

The C7–T1 joint slides along the torso −z axis (compression s positive) against a Voigt
spring–damper: Q_s = −(k1·s + c1·ṡ). Absent: s locked (a ball-and-socket neck).
"""

from .base import SLIP, Effect, Param


def law(s, s_rate, k1, c1):
    """Q_s (N) at slip s (m) and rate ṡ (m/s): the one definition (the kernel compiles it)."""
    return -(k1 * s + c1 * s_rate)


def _force(p):
    k1, c1 = p["k1"], p["c1"]
    return SLIP, lambda s, s_rate, t, t_on: law(s, s_rate, k1, c1)


EFFECT = Effect(
    name="slip_joint",
    summary="axial neck compliance at C7-T1 (linear spring and damper)",
    reference="thesis eqs 5-8..5-10, App. B ASD(2), ASD(4); model (iii) k1 = 50 lbf/in, c = 1.5 lbf·s/in",
    absent="s locked",
    params=(
        Param("k1", "N/m", 8756.34, 1e3, 1e5, "linear axial stiffness"),
        Param("c1", "N·s/m", 262.690, 0.0, 3000.0, "linear axial damping"),
    ),
    frees=SLIP,
    force=_force,
)
