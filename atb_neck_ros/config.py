"""ROS 2 parameter YAML <-> model configuration, validated with one-line errors (docs/design.md §6).

File shape (the node's own ``--params-file`` format; nested keys or dotted keys both work)::

    atb_neck:
      ros__parameters:
        drive_topic: /chest/imu
        onset_threshold: 19.6133          # m/s²
        effects:
          slip_joint: {enabled: true, k1: 8756.34, c1: 262.690}

Keys: ``drive_topic``, ``measured_topic``, ``onset_threshold`` (m/s²), ``integration.max_step``
(s), ``max_gap`` (s, node: reset after a longer drive gap), ``injury.tolerance_set``,
``plugins`` (effect plugins: file paths relative to this file, or module names; docs/design.md §8.1),
``drive_rotation`` (true: the driven segment pitches with the drive IMU's
angular_velocity.y, docs/design.md §4; false, the default: a drive gyro's noise is ignored),
``injury.warn_fraction``, ``markers.rate`` (Hz, node: figures on predicted/body, 0 = none),
``segments.<field>`` for every field of ``model/segments.py`` (masses
kg, inertias kg·m², vectors ``[x, z]`` m; see :func:`segment_params`), and per effect ``effects.<name>.enabled`` plus its parameters. Parameters of an enabled
effect that the file leaves out take the effect's typical value.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from . import yamlfile
from .errors import UserError
from .model import ModelSpec, check_spec
from .model.effects import REGISTRY, plugins as plugin_loader
from .model.model import MAX_STEP, ONSET_THRESHOLD
from .model import segments as segmod
from .model.segments import L7
from .topics import HEAD_IMU, SEAT_IMU

NODE_NAME = "atb_neck"
SCALARS = {  # key -> (default, unit)
    "onset_threshold": (ONSET_THRESHOLD, "m/s²"),
    "integration.max_step": (MAX_STEP, "s"),
    "max_gap": (0.05, "s"),
    "injury.warn_fraction": (0.2, "1"),
    "markers.rate": (50.0, "Hz"),        # node: predicted/body figures per second, 0 = none
}
MARKERS_MAX_RATE = 1000.0               # Hz: at most one figure per drive sample at 1 kHz
STRINGS = {"drive_topic": SEAT_IMU, "measured_topic": HEAD_IMU,
           "injury.tolerance_set": "fmvss208_h3_50m"}


@dataclass(frozen=True)
class Config:
    """A loaded config: the model spec, the topics, node settings and disabled effect values."""

    spec: ModelSpec = field(default_factory=ModelSpec)
    drive_topic: str = SEAT_IMU
    measured_topic: str = HEAD_IMU
    max_gap: float = 0.05
    tolerance_set: str = "fmvss208_h3_50m"
    warn_fraction: float = 0.2
    disabled: dict = field(default_factory=dict)     # effect -> params kept while disabled
    source: str = "defaults"
    plugins: tuple = ()          # plugin sources the file names (absolute paths or modules)
    refit: tuple = ()            # "effects.<name>.<param>" the user marks as uncertain: the
                                 # diagnosis re-estimates them with every candidate
    markers_rate: float = 50.0   # Hz, node: predicted/body (model/figure.py), 0 = none
    drive_rotation: bool = False  # the driven segment pitches with the drive's pitch rate

    def pitch_rate(self, drive_series):
        """The drive's pitch rate (rad/s) the model follows, or None when it does not rotate:
        one rule for the node's and every offline path's drive."""
        return np.asarray(drive_series.values["ang"][:, 1], float) if self.drive_rotation \
            else None

    def with_spec(self, spec: ModelSpec) -> "Config":
        disabled = {k: v for k, v in self.disabled.items() if k not in spec.effects}
        return replace(self, spec=spec, disabled=disabled)


def flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _number(key, v, unit):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise UserError(f"{key}: {v!r} is not a finite number ({unit})")
    return float(v)


def from_params(flat: dict, source: str = "parameters") -> Config:
    """Build a Config from flat dotted parameters (what the node and YAML files hold)."""
    effects, disabled, segs = {}, {}, {}
    scalars = {k: d for k, (d, _) in SCALARS.items()}
    strings = dict(STRINGS)
    per_effect: dict = {}
    plugin_refs, refit, rotation = (), (), False
    for key, v in flat.items():
        if key == "drive_rotation":
            if not isinstance(v, bool):
                raise UserError(f"drive_rotation: {v!r} must be true or false")
            rotation = v
        elif key == "plugins":
            plugin_refs = plugin_list(v)
        elif key == "refit":
            refit = refit_list(v)
        elif key in SCALARS:
            scalars[key] = _number(key, v, SCALARS[key][1])
        elif key in STRINGS:
            if not isinstance(v, str) or not v:
                raise UserError(f"{key}: {v!r} must be a non-empty string")
            strings[key] = v
        elif key.startswith("segments."):
            name = segment_field(key)
            segs[name] = segmod.value(name, v)
        elif key.startswith("effects."):
            parts = key.split(".")
            if len(parts) != 3 or parts[1] not in REGISTRY:
                raise UserError(f"{key}: unknown effect key (effects: {', '.join(REGISTRY)})")
            per_effect.setdefault(parts[1], {})[parts[2]] = v
        else:
            raise UserError(f"{key}: unknown key in {source}")
    for name, kv in per_effect.items():
        eff = REGISTRY[name]
        enabled = kv.pop("enabled", False)
        if not isinstance(enabled, bool):
            raise UserError(f"effects.{name}.enabled: {enabled!r} must be true or false")
        params = eff.typical()
        for pname, v in kv.items():
            try:
                p = eff.param(pname)
            except KeyError:
                raise UserError(f"effects.{name}.{pname}: unknown parameter (known: "
                                f"{', '.join(q.name for q in eff.params)})") from None
            params[pname] = _number(f"effects.{name}.{pname}", v, p.unit)
        (effects if enabled else disabled)[name] = params
    spec = ModelSpec(effects, scalars["onset_threshold"], scalars["integration.max_step"],
                     replace(L7, **segs))
    check_spec(spec)
    for name, params in disabled.items():     # disabled values must be valid when enabled
        check_spec(ModelSpec({**{r: REGISTRY[r].typical() for r in REGISTRY[name].requires},
                              name: params}))
    if not scalars["max_gap"] > 0:
        raise UserError(f"max_gap: {scalars['max_gap']!r} s must be positive")
    if not 0.0 <= scalars["markers.rate"] <= MARKERS_MAX_RATE:
        raise UserError(f"markers.rate: {scalars['markers.rate']!r} Hz is outside "
                        f"[0, {MARKERS_MAX_RATE:g}] Hz (0: no predicted/body)")
    return Config(spec, strings["drive_topic"], strings["measured_topic"], scalars["max_gap"],
                  strings["injury.tolerance_set"], scalars["injury.warn_fraction"], disabled,
                  source, plugin_refs, refit, scalars["markers.rate"], rotation)


def refit_list(v) -> tuple:
    """The ``refit`` key (or ``--refit``): parameters of the starting config the user marks
    as uncertain, each ``effects.<name>.<param>`` (the ``effects.`` prefix may be left out)
    naming a fitted parameter of a library or plugin effect."""
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not all(isinstance(x, str) and x for x in v):
        raise UserError(f"refit: {v!r} must be a list of effects.<name>.<param> keys")
    out = []
    for item in v:
        key = item if item.startswith("effects.") else f"effects.{item}"
        parts = key.split(".")
        if len(parts) != 3 or parts[1] not in REGISTRY:
            raise UserError(f"refit: {item!r} is not effects.<name>.<param> of a known effect "
                            f"(effects: {', '.join(REGISTRY)})")
        fitted = [p.name for p in REGISTRY[parts[1]].fitted()]
        if parts[2] not in fitted:
            raise UserError(f"refit: {item!r}: {parts[2]} is not a fitted parameter of "
                            f"{parts[1]} (fitted: {', '.join(fitted)})")
        if key not in out:
            out.append(key)
    return tuple(out)


# -- segments.<field> keys (model/segments.py; the subjects file derives them, model/subjects.py)
def segment_field(key: str) -> str:
    """The Segments field of a ``segments.<field>`` key; UserError listing the known ones."""
    name = key[len("segments."):]
    if name not in segmod.FIELDS:
        raise UserError(f"{key}: unknown segment key (known: {', '.join(segmod.FIELDS)})")
    return name


def segment_params(seg) -> dict:
    """``segments.<field>`` -> value (float, or [x, z] list of floats) of every field."""
    return {f"segments.{k}": v for k, v in segmod.as_doc(seg).items()}


def with_segments(cfg: "Config", seg) -> "Config":
    """``cfg`` with its model's segments replaced (validated: UserError naming the key)."""
    spec = ModelSpec(cfg.spec.effects, cfg.spec.onset_threshold, cfg.spec.max_step, seg)
    check_spec(spec)
    return replace(cfg, spec=spec)


def plugin_list(v) -> tuple:
    """The ``plugins`` key's value as a tuple of references (one string is a one-item list)."""
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not all(isinstance(x, str) and x for x in v):
        raise UserError(f"plugins: {v!r} must be a list of file paths or module names")
    return tuple(v)


def load(path) -> Config:
    """Load and validate a ROS 2 parameter YAML config; any problem -> one-line UserError."""
    path = Path(path)
    doc = yamlfile.read(path, "config file")
    if not isinstance(doc, dict) or len(doc) != 1:
        raise UserError(f"{path}: expected one top-level node name (e.g. '{NODE_NAME}:')")
    (node, body), = doc.items()
    if node not in (NODE_NAME, "/**") or not isinstance(body, dict) or \
            not isinstance(body.get("ros__parameters"), dict):
        raise UserError(f"{path}: expected '{NODE_NAME}: ros__parameters: ...'")
    params = body["ros__parameters"]
    if "plugins" in params:
        try:
            refs = plugin_list(params["plugins"])
        except UserError as e:
            raise UserError(f"{path}: {e}") from None
        # effect plugins first: the effects.<plugin>.* keys below need them (docs/design.md §8.1)
        params = {**params, "plugins": [plugin_loader.resolve(r, path.parent) for r in refs]}
        try:
            plugin_loader.load_all(params["plugins"])
        except UserError as e:
            raise UserError(f"{path}: plugins: {e}") from None
    try:
        return from_params(flatten(params), str(path))
    except UserError as e:
        raise UserError(f"{path}: {e}") from None


def to_params(cfg: Config) -> dict:
    """Flat dotted parameters of a config (every effect, enabled or not)."""
    s = cfg.spec
    flat = {"drive_topic": cfg.drive_topic, "measured_topic": cfg.measured_topic,
            "onset_threshold": s.onset_threshold, "integration.max_step": s.max_step,
            "max_gap": cfg.max_gap, "injury.tolerance_set": cfg.tolerance_set,
            "injury.warn_fraction": cfg.warn_fraction, "markers.rate": cfg.markers_rate,
            "drive_rotation": cfg.drive_rotation}
    flat.update(segment_params(s.segments))
    if cfg.plugins:
        flat["plugins"] = list(cfg.plugins)
    for name, eff in REGISTRY.items():
        on = name in s.effects
        params = s.effects.get(name) or cfg.disabled.get(name) or eff.typical()
        flat[f"effects.{name}.enabled"] = on
        for p in eff.params:
            flat[f"effects.{name}.{p.name}"] = float(params[p.name])
    return flat


def dump(cfg: Config, path, header: str = "") -> None:
    """Write a config as ROS 2 parameter YAML (enabled effects and any kept disabled ones)."""
    s = cfg.spec
    effects = {}
    for name in REGISTRY:
        if name in s.effects:
            effects[name] = {"enabled": True, **{k: float(v) for k, v in s.effects[name].items()}}
        elif name in cfg.disabled:
            effects[name] = {"enabled": False,
                             **{k: float(v) for k, v in cfg.disabled[name].items()}}
    body = {"drive_topic": cfg.drive_topic, "measured_topic": cfg.measured_topic,
            "onset_threshold": float(s.onset_threshold),
            "integration": {"max_step": float(s.max_step)}, "effects": effects}
    refs = plugin_refs(cfg, Path(path).resolve().parent)
    if refs:
        body = {"plugins": refs, **body}
    if cfg.refit:
        body["refit"] = list(cfg.refit)
    if cfg.drive_rotation:
        body["drive_rotation"] = True
    if s.segments != L7:
        body["segments"] = segmod.as_doc(s.segments)
    text = yaml.safe_dump({NODE_NAME: {"ros__parameters": body}}, sort_keys=False)
    lines = "".join(f"# {ln}\n" if ln else "#\n" for ln in header.splitlines())
    try:        # a new output directory is made, as every -o of the CLI does
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(lines + text)
    except OSError as e:
        raise UserError(f"cannot write the config {path}: {e.strerror or e}") from None


def plugin_refs(cfg: Config, where: Path) -> list:
    """The ``plugins`` a written config needs: the file's own plus those of the plugin effects
    it names (from --plugin), file paths relative to ``where`` (the output's directory);
    entry-point plugins load by themselves."""
    named = list(cfg.spec.effects) + list(cfg.disabled)
    sources = list(cfg.plugins) + [plugin_loader.source_of(n) for n in named
                                   if plugin_loader.source_of(n)]
    eps = plugin_loader.entry_point_modules()
    out = []
    for src in sources:
        if src in eps:
            continue
        ref = os.path.relpath(src, where) if plugin_loader.is_path(src) else src
        if ref not in out:
            out.append(ref)
    return out


DEFAULT_CONFIG = "l7_fitted.yaml"


def default_config_path():
    """config/l7_fitted.yaml next to the package (source / editable install) or in the ament
    share directory (colcon install), else None."""
    here = Path(__file__).resolve().parent
    candidates = [here.parent / "config" / DEFAULT_CONFIG]
    for up in here.parents:                         # <prefix>/lib/python3.X/site-packages/...
        candidates.append(up / "share" / "atb_neck_ros" / "config" / DEFAULT_CONFIG)
    return next((c for c in candidates if c.exists()), None)


def default_config() -> Config:
    """The node's defaults: the L7 ladder's result (config/l7_fitted.yaml) when installed,
    else thesis model (iii); the drive stays /seat/imu."""
    path = default_config_path()
    if path is not None:
        return replace(load(path), drive_topic=SEAT_IMU, source=f"defaults ({path.name})")
    return Config(spec=ModelSpec({"slip_joint": {"k1": 8756.34, "c1": 262.690},
                                  "slip_hardening": {"k2": 689476.0}}), source="defaults")


def bounds(key: str):
    """(lower, upper) of an effect parameter key, else None."""
    parts = key.split(".")
    if len(parts) == 3 and parts[0] == "effects" and parts[2] != "enabled":
        p = REGISTRY[parts[1]].param(parts[2])
        return p.lower, p.upper
    return None


def refusal(key: str, value, source: str) -> str:
    """Why ``source`` (a params file) is refused for ``key`` = ``value``: the same line the
    CLI gives (`model.out_of_bounds`) for a value outside its range."""
    from .model.model import out_of_bounds
    parts = key.split(".")
    if len(parts) == 3 and parts[0] == "effects" and parts[1] in REGISTRY and \
            parts[2] != "enabled":
        try:
            return f"{source}: {out_of_bounds(key, value, REGISTRY[parts[1]].param(parts[2]))}"
        except KeyError:
            pass
    return f"{source}: {key}: {value!r} refused ({describe(key)})"


def describe(key: str) -> str:
    """Parameter description for the node's descriptors: unit, bounds, meaning."""
    if key.startswith("effects."):
        _, name, pname = key.split(".")
        eff = REGISTRY[name]
        if pname == "enabled":
            return f"enable {name}: {eff.summary} (absent: {eff.absent}; {eff.reference})"
        p = eff.param(pname)
        return f"{p.meaning} [{p.unit}], range {p.lower:g}..{p.upper:g}"
    if key in SCALARS:
        return f"[{SCALARS[key][1]}]"
    if key.startswith("segments.") and key[9:] in segmod.FIELDS:
        return segmod.describe(key[9:])
    return key


def config_for_overrides(effects_given: bool) -> Config:
    """The node's declared defaults: the default config, or — when the user's parameters say
    anything about the effects — the same with every effect disabled (typical values kept)."""
    cfg = default_config()
    if not effects_given:
        return cfg
    disabled = {n: dict(cfg.spec.effects.get(n) or cfg.disabled.get(n) or e.typical())
                for n, e in REGISTRY.items()}
    return replace(cfg, spec=ModelSpec({}, cfg.spec.onset_threshold, cfg.spec.max_step,
                                       cfg.spec.segments), disabled=disabled)
