"""The ATB joint torque law shared by neck_pitch and head_pitch (thesis eqs 4-1..4-4).

With δ = θ − θ0 the deflection from the joint's neutral (resting) angle θ0 (docs/design.md §9.2):
T = −sign(δ)·[S1|δ| + stop] − (V1·ω + V2·ω / max(|ω|, V3)),
stop = 0 for |δ| ≤ S5, else (S2·e² + S3·e³)·(S4 if δ·ω < 0 else 1), e = |δ| − S5.
S4 is the energy-dissipation factor applied while the joint unloads beyond the stop (eq 4-3).
θ0 = 0 is the thesis's law (the upright reference posture); a flexed (θ0 > 0) or extended
(θ0 < 0) resting posture shifts the spring and its stops together, as the ATB's joint
"initial position" input does. The law is discontinuous at δ·ω = 0 beyond the stop: integrate
it with a fixed step. This function is the single definition of the law (a compiled kernel
must reproduce it).
"""

from .base import Effect, Param


def stop_torque(a, unloading, S2, S3, S4, S5):
    """The ATB stop's magnitude (N·m) at a deflection of magnitude ``a`` (rad), eq 4-3:
    0 within S5, else (S2·e² + S3·e³), times S4 while ``unloading`` (e = a − S5). The one
    definition: the joints' law and ``flexion_hysteresis`` (the same stop on θ1 + θ2)."""
    if a <= S5:
        return 0.0
    e = a - S5
    stop = S2 * e * e + S3 * e * e * e
    if unloading:
        stop *= S4
    return stop


def atb_torque(theta, omega, S1, S2, S3, S4, S5, V1, V2, V3, theta0=0.0):
    """ATB joint torque (N·m) for angle θ (rad) and rate ω (rad/s), eqs 4-1..4-4, with the
    spring and stops measured from the neutral angle θ0 (rad)."""
    theta = theta - theta0
    a = abs(theta)
    spring = S1 * a
    if a > S5:
        spring += stop_torque(a, theta * omega < 0.0, S2, S3, S4, S5)
    if theta < 0.0:
        spring = -spring
    elif theta == 0.0:
        spring = 0.0
    return -spring - (V1 * omega + V2 * omega / max(abs(omega), V3))


PITCH_PARAMS = (
    Param("S1", "N·m/rad", 300.0, 0.0, 3000.0, "linear spring coefficient"),
    # the stop terms only act beyond S5 (25°): not identifiable from small rotations, so the
    # diagnosis holds them at GEBOD values unless asked (atb-neck fit --params)
    Param("S2", "N·m/rad²", 1854.54, 0.0, 2e4, "quadratic stop coefficient", fit=False),
    Param("S3", "N·m/rad³", 0.0, 0.0, 2e4, "cubic stop coefficient", fit=False),
    Param("S4", "1", 0.7, 0.0, 1.0, "energy-dissipation factor on unloading", fit=False),
    Param("S5", "rad", 0.436332, 0.05, 1.5, "joint stop angle", fit=False),
    Param("V1", "N·m·s/rad", 1.0, 0.0, 20.0, "linear viscous coefficient"),
    Param("V2", "N·m", 0.0, 0.0, 20.0, "Coulomb friction torque"),
    Param("V3", "rad/s", 0.1, 0.01, 10.0, "rate at which full Coulomb friction applies",
          fit=False),
    # Resting posture, not a property the drop identifies: held unless asked. ±0.5 rad
    # (±28.6°) spans the head-on-neck ranges of motion Frisch & Cooper used (22.5° flexion,
    # 18.9° extension; thesis §2) and Freivalds & McCauley's initial angles (±15°), well
    # inside the neck-on-T1 ranges (61.9° / 61.5°); a neutral angle beyond it would rest the
    # joint on its own stop. Optional: a config or spec without it means the upright θ0 = 0.
    Param("theta0", "rad", 0.0, -0.5, 0.5, "neutral (resting) angle, + flexion", fit=False,
          optional=True),
)


def pitch_effect(name, coordinate, where, reference):
    """An ATB pitch joint at one articulation, freeing ``coordinate``."""

    def _force(p):
        k = tuple(p[q.name] for q in PITCH_PARAMS)
        return coordinate, lambda th, om, t, t_on: atb_torque(th, om, *k)

    return Effect(
        name=name,
        summary=f"pitch rotation at {where} with the ATB torque law",
        reference=reference,
        absent=f"{('s', 'θ1', 'θ2')[coordinate]} locked",
        params=PITCH_PARAMS,
        frees=coordinate,
        force=_force,
    )
