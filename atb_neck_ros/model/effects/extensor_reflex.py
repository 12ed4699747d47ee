"""extensor_reflex: the neck extensors, activated after onset, resist the head's flexion from T1.

With φ = θ1 + θ2 the head's pitch relative to the driven segment and a(t) the activation of
``active_muscle`` (its one definition: 0 before t_on + t_delay, then 1 − exp(−(t − t_on −
t_delay)/tau)), the extensors add

    M = −a(t)·(K_e·φ + C_e·φ̇),

a stiffness and damping of the flexion that grow in once the reflex has fired, applied as a
couple between head and torso (``effects.base.FLEXION``). A braced volunteer's tone from the
start is the joints' own S1, V1; this is what changes during the impact.

Evidence: thesis §4.1 (muscle needs ≥ 10 ms to start contracting) and ch. 6 (active
contraction apparent from ≈ 30 ms in the L7 drop); in the NBDL frontal records the head's
angular acceleration turns sharply negative at ≈ 110–130 ms, at 20–50° of rotation, before a
chin could reach the chest (docs/volunteers.md). Bounds unverified: t_delay and tau as
``active_muscle``; K_e up to 200 N·m/rad and C_e up to 10 N·m·s/rad are an order of magnitude
above the fitted pitch-joint S1 and V1 of these volunteers.
"""

from .active_muscle import activation
from .base import FLEXION, Effect, Param


def law(phi, phi_rate, a, K_e, C_e):
    """Moment (N·m, + flexion) at total flexion φ (rad), rate φ̇ (rad/s) and activation a:
    the one definition (the kernel compiles it)."""
    return -a * (K_e * phi + C_e * phi_rate) if a != 0.0 else 0.0


def _force(p):
    t_delay, tau, K_e, C_e = p["t_delay"], p["tau"], p["K_e"], p["C_e"]

    def term(phi, phi_rate, t, t_on):
        return law(phi, phi_rate, activation(t, t_on, t_delay, tau), K_e, C_e)

    return FLEXION, term


EFFECT = Effect(
    name="extensor_reflex",
    summary="neck extensors activated after onset stiffen and damp the head's flexion from T1",
    reference="thesis §4.1 (≥ 10 ms to contract), ch. 6 (contraction from ≈ 30 ms); "
              "bounds unverified",
    absent="a ≡ 0",
    params=(
        Param("t_delay", "s", 0.060, 0.010, 0.150, "delay from onset to activation"),
        Param("tau", "s", 0.020, 0.005, 0.100, "activation time constant"),
        Param("K_e", "N·m/rad", 20.0, 0.0, 200.0, "added flexion stiffness when fully active"),
        Param("C_e", "N·m·s/rad", 1.0, 0.0, 10.0, "added flexion damping when fully active"),
    ),
    requires=("neck_pitch", "head_pitch"),
    force=_force,
)
