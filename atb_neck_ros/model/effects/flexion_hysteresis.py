"""flexion_hysteresis: large-angle stiffening of the head's flexion from T1, unloading softer.

With φ = θ1 + θ2 the head's pitch relative to the driven segment and e = |φ| − φ_h its
rotation beyond the onset angle φ_h, the neck's soft tissues (ligaments, stretched muscle)
resist with

    M = −sign(φ)·K_h·e²·(r_u if φ·φ̇ < 0 else 1)   for e > 0,   M = 0   for e ≤ 0,

the ATB joint stop's form (thesis eq 4-3, S2·e² with the energy-dissipation factor S4 on
unloading) on the total flexion instead of one joint, with the loading/unloading ratio r_u
fitted (MADYMO's and the ATB's joint hysteresis: the unloading curve is the loading curve
scaled down). A loading–unloading cycle 0 → A → 0 (A > φ_h) dissipates
(1 − r_u)·K_h·(A − φ_h)³/3 (J): the head returns from full flexion slowly, as volunteers do,
instead of springing back. Applied as a couple between head and torso (``effects.base.FLEXION``).

Bounds unverified: φ_h 0.05–1.5 rad as the ATB's S5; K_h 0–2e4 N·m/rad² as S2; r_u 0–1 as
S4 (GEBOD's S4 = 0.7, thesis Table 5.2).
"""

from .base import FLEXION, Effect, Param
from .pitch_joint import stop_torque


def law(phi, phi_rate, phi_h, K_h, r_u):
    """Moment (N·m, + flexion) at total flexion φ (rad) and rate φ̇ (rad/s): the ATB stop
    (``pitch_joint.stop_torque``, S2 = K_h, S3 = 0, S4 = r_u, S5 = φ_h) on θ1 + θ2 (the
    kernel compiles it)."""
    m = stop_torque(abs(phi), phi * phi_rate < 0.0, K_h, 0.0, r_u, phi_h)
    return -m if phi > 0.0 else m


def _force(p):
    phi_h, K_h, r_u = p["phi_h"], p["K_h"], p["r_u"]
    return FLEXION, lambda phi, phi_rate, t, t_on: law(phi, phi_rate, phi_h, K_h, r_u)


EFFECT = Effect(
    name="flexion_hysteresis",
    summary="large-angle stiffening of the head's flexion from T1, softer on unloading",
    reference="thesis eq 4-3 (ATB stop S2·e², energy-dissipation factor S4 on unloading), "
              "GEBOD S4 = 0.7 (thesis Table 5.2); on θ1 + θ2; bounds unverified",
    absent="K_h = 0",
    params=(
        Param("phi_h", "rad", 0.8, 0.05, 1.5, "onset angle of the stiffening (|θ1 + θ2|)"),
        Param("K_h", "N·m/rad²", 500.0, 0.0, 2e4, "quadratic stiffening while loading"),
        Param("r_u", "1", 0.3, 0.0, 1.0, "unloading/loading stiffness ratio (1: elastic)"),
    ),
    requires=("neck_pitch", "head_pitch"),
    force=_force,
)
