"""What an effect is: one named, self-describing physical ingredient of the head/neck model.

An :class:`Effect` carries its parameters (name, SI unit, typical starting value, physiological
bounds, meaning), its absent state, the thesis equation or source it implements, the effects it
needs, and the hooks through which it enters the equations of motion (docs/design.md §4.2):

``frees``
    the generalised coordinate it unlocks (0 = slip s, 1 = neck pitch θ1, 2 = head pitch θ2);
``force``
    ``force(p) -> (coordinate, term)`` with ``term(x, x_rate, t, t_on)`` the generalised force
    it adds on that coordinate (N or N·m); coordinate 3 (``FLEXION``) is the total flexion
    φ = θ1 + θ2, the head's pitch relative to the driven segment: a moment M on φ (a couple
    between head and torso) is M on θ1 and on θ2 alike (∂φ/∂θ1 = ∂φ/∂θ2 = 1, virtual work
    M·δφ), added in ``model.joint_forces`` only;
``drive_filter``
    ``drive_filter(p) -> DriveFilter`` turning the drive specific force into the torso's;
``segments``
    ``segments(p, seg) -> seg`` changing the segment mass properties;
``measurement``
    ``measurement(p) -> Measurement``: an effect between the body and a sensor (docs/design.md §8.2),
    mapping the predicted sensor channels (``SENSOR_CHANNELS``) to what the sensor reads.

Hooks an effect does not need stay ``None``. The model builder and the diagnosis know nothing
about any particular effect; they only read these fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

SLIP, NECK_PITCH, HEAD_PITCH = 0, 1, 2
COORDINATE_NAMES = ("c7_t1_slip", "c7_t1_pitch", "c0_c1_pitch")
# what a force may also act on (not a coordinate of its own): φ = θ1 + θ2, head pitch
# relative to the driven segment; its moment enters both pitch coordinates
FLEXION = 3
# predicted head-IMU channels a measurement effect may map (names of the simulator's outputs):
# specific force x, z at the head IMU point (head frame, m/s²) and head pitch rate (rad/s)
SENSOR_CHANNELS = ("head_fx", "head_fz", "head_rate")


@dataclass(frozen=True)
class Param:
    """One effect parameter: SI unit, typical starting value and physiological bounds."""

    name: str
    unit: str
    typical: float
    lower: float
    upper: float
    meaning: str
    fit: bool = True      # fitted by default in diagnose/fit (False: not identifiable alone)
    optional: bool = False  # may be left out of a spec: it then takes its typical value


@dataclass(frozen=True)
class DriveFilter:
    """Extra first-order states between the drive and the torso (e.g. seat cushion/buttocks).

    ``init(fx, fz) -> states`` (static), ``rate(states, fx, fz) -> d states/dt``,
    ``torso(states, fx, fz) -> (fTx, fTz)``.
    """

    n_states: int
    init: Callable
    rate: Callable
    torso: Callable


@dataclass(frozen=True)
class Measurement:
    """What a sensor reads of predicted channels, per step with its own state (docs/design.md §8.2).

    ``init(t, y) -> state``: the sensor at rest reading ``y`` (a tuple, one value per channel)
    at time ``t`` (s); ``step(state, t, y) -> (state, reading)``: the next sample. This per-step
    form is the only one: the batch simulation loops it (``model.measurement``).
    """

    channels: tuple
    init: Callable
    step: Callable


@dataclass(frozen=True)
class Effect:
    """A named effect of the library (docs/design.md §4.2). See the module docstring for the hooks."""

    name: str
    summary: str
    reference: str
    absent: str
    params: tuple[Param, ...]
    requires: tuple[str, ...] = ()
    frees: Optional[int] = None
    force: Optional[Callable] = None
    drive_filter: Optional[Callable] = None
    segments: Optional[Callable] = None
    measurement: Optional[Callable] = None

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def fitted(self) -> tuple:
        """Parameters the diagnosis fits by default."""
        return tuple(p for p in self.params if p.fit)

    def typical(self) -> dict[str, float]:
        """Typical starting values, the fit's first guess."""
        return {p.name: p.typical for p in self.params}
