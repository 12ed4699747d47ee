"""What an effect is: one named, self-describing physical ingredient of the head/neck model.

An :class:`Effect` carries its parameters (name, SI unit, typical starting value, physiological
bounds, meaning), its absent state, the thesis equation or source it implements, the effects it
needs, and the hooks through which it enters the equations of motion (SPEC §4.2):

``frees``
    the generalised coordinate it unlocks (0 = slip s, 1 = neck pitch θ1, 2 = head pitch θ2);
``force``
    ``force(p) -> (coordinate, term)`` with ``term(x, x_rate, t, t_on)`` the generalised force
    it adds on that coordinate (N or N·m);
``drive_filter``
    ``drive_filter(p) -> DriveFilter`` turning the drive specific force into the torso's;
``segments``
    ``segments(p, seg) -> seg`` changing the segment mass properties.

Hooks an effect does not need stay ``None``. The model builder and the diagnosis know nothing
about any particular effect; they only read these fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

SLIP, NECK_PITCH, HEAD_PITCH = 0, 1, 2
COORDINATE_NAMES = ("c7_t1_slip", "c7_t1_pitch", "c0_c1_pitch")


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
class Effect:
    """A named effect of the library (SPEC §4.2). See the module docstring for the hooks."""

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
