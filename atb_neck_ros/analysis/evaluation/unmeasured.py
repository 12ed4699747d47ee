"""Channels a record does not hold, and what the analysis cannot judge without them.

A lab record rarely has every axis. `atb-neck import` still writes a full message (0 on the
axes it lacks, to keep the layout) and lists those axes in the bag's ``custom_data`` under
``unmeasured`` (JSON, ``"TOPIC field.axis"``). A zero is not data: an analysis that scored it
would fit effects to a drive axis that was never measured (a pitch joint "explains" the head's
fore-aft response to a seat x it was told was 0). So every command reads the mark here,
through `gaps`: which channels not to score, and which library effects cannot be judged.

A bag without the mark (written elsewhere) is read the same way for a gyro axis that is
exactly 0 at every sample: an IMU without a gyro (REP-145 "not provided") is written so,
while a real gyro's noise moves its last digit. Accelerometer axes count only when marked: a
noise-free synthetic drive may hold an exact 0 on purpose.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
from ...topics import HEAD_IMU

MARK = "unmeasured"                       # custom_data key written by `atb-neck import`
HEAD = HEAD_IMU

# (field of a topic, the analysis channels it carries): the head IMU's own axes
HEAD_FIELDS = {"linear_acceleration.x": ("head_fx",), "linear_acceleration.z": ("head_fz",),
               "angular_velocity.y": ("head_rate",)}
# what the pitch joints show in: with neither scored, a pitch effect cannot be judged
PITCH_JOINTS = ("neck_pitch", "head_pitch")
PITCH_CHANNELS = ("head_fx", "head_rate")


def pitch_effects() -> tuple:
    """The pitch joints and every registered effect that acts through them (``requires`` one:
    the frontal-flexion effects, a plugin's alike): what a record without the fore-aft drive,
    or without head x and pitch rate, cannot judge."""
    from ...model.effects import REGISTRY
    return PITCH_JOINTS + tuple(n for n, e in REGISTRY.items()
                                if n not in PITCH_JOINTS and set(e.requires) & set(PITCH_JOINTS))


@dataclass(frozen=True)
class Gap:
    """One unmeasured axis: ``axis`` "TOPIC field.axis"; ``channels`` not scored because of it;
    ``effects`` that cannot be judged without it; ``why`` says so in words."""

    axis: str
    channels: tuple
    effects: tuple
    why: str

    def as_dict(self) -> dict:
        return {"axis": self.axis, "words": words(self.axis), "channels_not_scored":
                list(self.channels), "effects_not_judged": list(self.effects), "why": self.why}


def words(axis: str) -> str:
    """"/seat/imu linear_acceleration.x" -> "seat x"; angular_velocity.y -> "seat pitch rate"."""
    topic, _, fa = axis.partition(" ")
    kind, _, a = fa.partition(".")
    place = topic.strip("/").split("/")[0]
    if kind == "angular_velocity":
        return f"{place} {({'x': 'roll', 'y': 'pitch', 'z': 'yaw'})[a]} rate"
    return f"{place} {a}"


def marked(bag) -> set:
    """Axes the bag says (``custom_data`` ``unmeasured``) or shows (a gyro axis exactly 0 at
    every sample) it does not hold, as "TOPIC field.axis"."""
    out = set()
    custom = getattr(bag, "custom", None) or {}
    for key in (MARK, f"source.{MARK}"):          # a recording keeps its source's marks
        try:
            out |= set(json.loads(custom.get(key) or "[]"))
        except (TypeError, ValueError):
            pass
    for topic, s in getattr(bag, "series", {}).items():
        if getattr(s, "msgtype", "") != "sensor_msgs/msg/Imu" or len(s) < 2:
            continue
        v = s.values.get("ang")
        if v is None:
            continue
        for k, a in enumerate("xyz"):
            if not np.any(v[:, k] != 0.0):
                out.add(f"{topic} angular_velocity.{a}")
    return out


def gaps(bag, drive_topic: str) -> list:
    """The gaps that matter to the planar model driven from ``drive_topic``: its fore-aft drive
    (x; the model is driven by x and z, y is out of plane) and the head IMU's scored axes."""
    miss = marked(bag)
    out = []
    if f"{drive_topic} linear_acceleration.x" in miss:
        out.append(Gap(f"{drive_topic} linear_acceleration.x", PITCH_CHANNELS, pitch_effects(),
                       f"the model's fore-aft drive was not measured: head x and head pitch "
                       f"rate are predicted from a {words(drive_topic + ' linear_acceleration.x')} "
                       f"of 0, and the pitch joints (neck_pitch, head_pitch), which the fore-aft "
                       f"drive excites, cannot be judged without it"))
    for fa, chans in HEAD_FIELDS.items():
        axis = f"{HEAD} {fa}"
        if axis in miss:
            out.append(Gap(axis, chans, (), f"{words(axis)} was not measured: not scored"))
    lost = {c for g in out for c in g.channels}
    if all(c in lost for c in PITCH_CHANNELS) and not any(g.effects for g in out):
        out.append(Gap("head x and head pitch rate", (), pitch_effects(),
                       "neither head x nor head pitch rate was measured: the pitch joints "
                       "(neck_pitch, head_pitch) show in nothing else, so they cannot be judged"))
    return out


def not_scored(gs) -> set:
    return {c for g in gs for c in g.channels}


def not_judged(gs) -> set:
    return {e for g in gs for e in g.effects}


def sentence(gs) -> str:
    """One sentence for a verdict or a report: "not measured: seat x (…); neck_pitch,
    head_pitch not judged"; '' when nothing is missing."""
    if not gs:
        return ""
    axes = [words(g.axis) if " " in g.axis and g.axis.startswith("/") else g.axis for g in gs]
    eff = sorted(not_judged(gs))
    chans = sorted(not_scored(gs))
    return ("not in the record: " + ", ".join(axes)
            + (f"; not scored: {', '.join(chans)}" if chans else "")
            + (f"; cannot be judged without {'it' if len(gs) == 1 else 'them'}: "
               f"{', '.join(eff)}" if eff else ""))
