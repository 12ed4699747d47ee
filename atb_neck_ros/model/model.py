"""Model assembly: a set of enabled effects + segments -> a :class:`Model` the integrator steps.

The builder reads only the effects' hooks (``frees``, ``force``, ``drive_filter``,
``segments``, ``measurement``); it knows nothing about any particular effect.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from ..errors import UserError
from .effects import REGISTRY
from .effects.base import DriveFilter
from .segments import G, L7, Segments, check as check_segments

ONSET_THRESHOLD = 2.0 * G      # m/s², docs/design.md §4
MAX_STEP = 1.0e-3              # s; halving it changes the L7 head peak by < 1e-4 % (test/model)


@dataclass(frozen=True)
class ModelSpec:
    """What a config says about the model: enabled effects with all their parameters."""

    effects: dict = field(default_factory=dict)      # name -> {param: value}
    onset_threshold: float = ONSET_THRESHOLD         # m/s²
    max_step: float = MAX_STEP                       # s
    segments: Segments = L7

    def __post_init__(self):
        # parameters added to an effect later (optional ones, e.g. a pitch joint's theta0)
        # take their typical value, so specs written before them mean what they meant
        filled = {}
        for name, params in self.effects.items():
            eff = REGISTRY.get(name)
            missing = [p for p in eff.params if p.optional and p.name not in params] \
                if eff is not None and isinstance(params, dict) else []
            filled[name] = {**params, **{p.name: p.typical for p in missing}} if missing \
                else params
        object.__setattr__(self, "effects", filled)

    def with_effect(self, name: str, params: dict) -> "ModelSpec":
        eff = dict(self.effects)
        eff[name] = dict(params)
        return ModelSpec(eff, self.onset_threshold, self.max_step, self.segments)

    def without_effect(self, name: str) -> "ModelSpec":
        eff = {k: v for k, v in self.effects.items() if k != name}
        return ModelSpec(eff, self.onset_threshold, self.max_step, self.segments)


@dataclass(frozen=True)
class Model:
    """A built model: free coordinates, generalised-force terms, drive filter, segments."""

    spec: ModelSpec
    segments: Segments
    free: tuple
    terms: tuple                  # per s, θ1, θ2, φ = θ1+θ2: (term(x, x_rate, t, t_on), …)
    drive_filter: Optional[DriveFilter]
    measurements: tuple = ()      # sensor-side effects (docs/design.md §8.2), applied after the body


def joint_forces(terms):
    """``joint(q0, q1, q2, v0, v1, v2, t, t_on) -> (Q0, Q1, Q2)``: Q_joint of a built model's
    force terms (``Model.terms``: per coordinate s, θ1, θ2 and the total flexion φ = θ1 + θ2
    (``effects.base.FLEXION``), a tuple of ``term(x, x_rate, t, t_on)``), summed in registry
    order as the compiled kernel sums the library's laws. A moment on φ acts on θ1 and θ2
    alike (virtual work M·δφ, δφ = δθ1 + δθ2); with no such term the sums are untouched."""
    t_s, t_1, t_2, t_f = terms

    def joint(q0, q1, q2, v0, v1, v2, t, t_on):
        Q0 = 0.0
        for f in t_s:
            Q0 += f(q0, v0, t, t_on)
        Q1 = 0.0
        for f in t_1:
            Q1 += f(q1, v1, t, t_on)
        Q2 = 0.0
        for f in t_2:
            Q2 += f(q2, v2, t, t_on)
        if t_f:
            Qf = 0.0
            for f in t_f:
                Qf += f(q1 + q2, v1 + v2, t, t_on)
            Q1, Q2 = Q1 + Qf, Q2 + Qf
        return Q0, Q1, Q2
    return joint


def out_of_bounds(key: str, v, p) -> str:
    """The one wording of a refused value (CLI and node alike): key, value, unit, range."""
    shown = f"{v:g}" if isinstance(v, (int, float)) else repr(v)
    return f"{key}: {shown} {p.unit} is outside [{p.lower:g}, {p.upper:g}] {p.unit}"


def check_spec(spec: ModelSpec) -> None:
    """Raise UserError for an unknown effect, a missing prerequisite or an out-of-bounds value."""
    for name, params in spec.effects.items():
        eff = REGISTRY.get(name)
        if eff is None:
            raise UserError(f"effects.{name}: unknown effect (known: {', '.join(REGISTRY)})")
        for req in eff.requires:
            if req not in spec.effects:
                raise UserError(f"effects.{name}: needs effect '{req}' enabled")
        for p in eff.params:
            if p.name not in params:
                raise UserError(f"effects.{name}.{p.name}: missing value ({p.unit})")
            v = params[p.name]
            if not isinstance(v, (int, float)) or v != v or v in (float("inf"), float("-inf")):
                raise UserError(f"effects.{name}.{p.name}: {v!r} is not a finite number")
            if not p.lower <= v <= p.upper:
                raise UserError(out_of_bounds(f"effects.{name}.{p.name}", v, p))
        extra = set(params) - {p.name for p in eff.params}
        if extra:
            raise UserError(f"effects.{name}.{sorted(extra)[0]}: unknown parameter")
    if not spec.onset_threshold > 0:
        raise UserError(f"onset_threshold: {spec.onset_threshold!r} m/s² must be positive")
    if not 1e-6 <= spec.max_step <= 0.01:
        raise UserError(f"integration.max_step: {spec.max_step!r} s outside [1e-6, 0.01] s")
    check_segments(spec.segments)


def build(spec: ModelSpec) -> Model:
    """Assemble the model the integrator steps (docs/design.md §4.2 hooks), after :func:`check_spec`."""
    check_spec(spec)
    seg = spec.segments
    free, terms, dfilter, sensors = set(), ([], [], [], []), None, []
    for name in REGISTRY:                       # registry order: deterministic assembly
        if name not in spec.effects:
            continue
        eff, p = REGISTRY[name], spec.effects[name]
        if eff.segments is not None:
            seg = eff.segments(p, seg)
        if eff.frees is not None:
            free.add(eff.frees)
        if eff.force is not None:
            i, term = eff.force(p)
            terms[i].append(term)
        if eff.drive_filter is not None:
            dfilter = eff.drive_filter(p)
        if eff.measurement is not None:
            sensors.append(eff.measurement(p))
    return Model(spec, seg, tuple(sorted(free)), tuple(tuple(t) for t in terms), dfilter,
                 tuple(sensors))
