"""The effect library: every effect the model and the diagnosis know, by name (docs/design.md §4.2).

Adding an effect = one new module defining ``EFFECT`` + one line in ``REGISTRY`` + its tests.
"""

from . import (active_muscle, chin_chest, extensor_reflex, flexion_hysteresis, head_pitch,
               helmet_mass, neck_pitch, seat_coupling, slip_hardening, slip_joint,
               slip_quadratic_damping)
from .base import Effect, Param

REGISTRY: dict[str, Effect] = {
    m.EFFECT.name: m.EFFECT
    for m in (slip_joint, slip_hardening, slip_quadratic_damping, neck_pitch, head_pitch,
              active_muscle, seat_coupling, helmet_mass, chin_chest, flexion_hysteresis,
              extensor_reflex)
}

__all__ = ["REGISTRY", "Effect", "Param"]
