"""chin_chest: the chin meets the chest — a unilateral stiff, damped contact on the total flexion.

With φ = θ1 + θ2 the head's pitch relative to the driven segment (T1) and e = φ − φ_c its
flexion beyond the contact angle φ_c, the chest pushes the chin back with

    M = −max(0, K_c·e + C_c·φ̇)   for e > 0,   M = 0   for e ≤ 0,

a Kelvin–Voigt contact that only pushes (the max: the chest never pulls the chin), applied as
a couple between head and torso (``effects.base.FLEXION``: M on θ1 and θ2 alike). The ATB
model represents the same thing by contact ellipsoids of head and torso with a force–deflection
function and an energy-absorption factor; here it is reduced to the one angle that decides it.

Evidence: thesis ch. 6, Figure 6.1 and its text (the original ATB head/neck model under 10 G:
"full head rotation and chin-to-chest contact of the head and torso segment", a 34 G head z
spike at 142 ms "during the segment-segment contact"; page numbers are not in the OCR copy).
The bounds are unverified: φ_c 0.6–1.6 rad (34–92°) brackets the volunteers' head flexion
relative to T1 (head 78–94°, T1 17–28° in the sled frame, docs/volunteers.md); K_c up to
1e4 N·m/rad stops a 4.5 kg head at 15 G (≈ 70 N·m about C7–T1) within < 0.01 rad.
"""

from .base import FLEXION, Effect, Param


def law(phi, phi_rate, phi_c, K_c, C_c):
    """Contact moment (N·m, + flexion) at total flexion φ (rad) and rate φ̇ (rad/s): the one
    definition (the kernel compiles it)."""
    e = phi - phi_c
    if e <= 0.0:
        return 0.0
    push = K_c * e + C_c * phi_rate
    return -push if push > 0.0 else 0.0


def _force(p):
    phi_c, K_c, C_c = p["phi_c"], p["K_c"], p["C_c"]
    return FLEXION, lambda phi, phi_rate, t, t_on: law(phi, phi_rate, phi_c, K_c, C_c)


EFFECT = Effect(
    name="chin_chest",
    summary="chin-chest contact: a unilateral stiff, damped stop on the head's flexion from T1",
    reference="thesis ch. 6, Fig. 6.1 (ATB head/neck model: chin-to-chest contact, head z spike "
              "during the segment-segment contact); bounds unverified",
    absent="no contact",
    params=(
        Param("phi_c", "rad", 1.1, 0.6, 1.6, "contact angle: flexion of the head from T1 "
              "(θ1 + θ2) at which the chin meets the chest"),
        Param("K_c", "N·m/rad", 500.0, 0.0, 1e4, "contact stiffness"),
        Param("C_c", "N·m·s/rad", 5.0, 0.0, 100.0, "contact damping (only while pushing)"),
    ),
    requires=("neck_pitch", "head_pitch"),
    force=_force,
)
