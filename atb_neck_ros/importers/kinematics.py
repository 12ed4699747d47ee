"""Records of people: a map that declares what each channel is — an acceleration along fixed
(sled/lab, non-rotating) or body (the segment's own, rotating) axes, with gravity included or
removed; a rotation about y; an angular acceleration about y; a displacement relative to the
sled or to another segment — turned into what the package's IMU topics mean.

A map is *kinematic* when its channels carry ``kind``::

    axes: rep103
    time_column: time_ms
    time_unit: ms
    drive_topic: /chest/imu        # the driven segment (recorded in custom_data)
    frame: fixed                   # default for accelerations: fixed | body
    gravity: removed               # default for accelerations: removed | included
    channels:
      - {source: t1_x, topic: /chest/imu, kind: acceleration, axis: x, unit: g}
      - {source: t1_rot, topic: /chest/imu, kind: angle, axis: y, unit: deg}
      - {source: head_alpha, topic: /head/imu, kind: angular_acceleration, axis: y, unit: rad/s²}
      - {source: head_dx, topic: /head/imu, kind: displacement, axis: x, unit: mm,
         relative_to: /chest/imu}

Per topic: pitch θ = the declared angle (else the double integral of the angular
acceleration from rest, else 0); ``orientation`` = θ about y in the seat (sled) frame;
``angular_velocity.y`` = the cumulative trapezoid integral of the angular acceleration from
rest, or where only the angle is declared its central-difference derivative (``numpy.gradient``,
second order inside, one-sided at the ends); ``linear_acceleration`` = specific force in the
segment's frame, f = a − g⃗ (z up: a + (0, 0, g) with gravity removed), turned from fixed axes
into the segment's frame by θ with the model's rotation (:func:`to_body`). Accelerations
declared ``frame: body`` are already in the segment's frame: that step is skipped, and they
are turned into fixed axes for the checks (:mod:`.checks`).
"""

from __future__ import annotations

import json

import numpy as np

from ..analysis.evaluation.unmeasured import MARK
from ..errors import UserError
from ..model import G
from ..model.chain import pitch_quaternion, to_body
from . import checks as ck
from . import conventions as cv
from .record import FRAMES, common_span, rate_of, time_zero_entries
from ..topics import CHEST_IMU, HEAD_IMU, SEAT_IMU

KINDS = ("acceleration", "angle", "angular_acceleration", "displacement")
IMU_TOPICS = (SEAT_IMU, CHEST_IMU, HEAD_IMU)
AXES_FRAMES = ("fixed", "body")
GRAVITY = ("removed", "included")
ANGLE_UNITS = {"deg": np.pi / 180.0, "degree": np.pi / 180.0, "degrees": np.pi / 180.0,
               "°": np.pi / 180.0, "rad": 1.0, "radian": 1.0, "radians": 1.0}
ALPHA_UNITS = {"rad/s²": 1.0, "rad/s^2": 1.0, "rad/s2": 1.0,
               "deg/s²": np.pi / 180.0, "deg/s^2": np.pi / 180.0, "deg/s2": np.pi / 180.0}
FIELD_OF = {"acceleration": "linear_acceleration", "displacement": "point"}
SLED = "sled"


def is_kinematic(mapping: dict | None) -> bool:
    return bool(mapping) and any(isinstance(e, dict) and "kind" in e
                                 for e in mapping.get("channels", []))


def _pick(e: dict, mapping: dict, key: str, allowed, where: str, cli=None):
    v = e.get(key, mapping.get(key, cli))
    if v not in allowed:
        said = "not declared" if v is None else f"'{v}'"
        raise UserError(f"{where}: {key} {said} (declare {key}: {' or '.join(allowed)} on the "
                        f"channel or for the whole map)")
    return v


def _entry(e, k: int, mapping: dict, record, gravity_cli) -> dict:
    where = f"map channels[{k}]" + (f" ({e.get('source')})" if isinstance(e, dict) else "")
    if not isinstance(e, dict) or not {"source", "topic", "kind", "axis", "unit"} <= set(e):
        raise UserError(f"{where}: a kinematic channel needs source, topic, kind, axis and unit")
    kind, axis, topic = str(e["kind"]), str(e["axis"]), str(e["topic"])
    if kind not in KINDS:
        raise UserError(f"{where}: kind '{kind}' (expected {', '.join(KINDS)})")
    if topic not in IMU_TOPICS:
        raise UserError(f"{where}: topic '{topic}' (expected one of {', '.join(IMU_TOPICS)})")
    rotation = kind in ("angle", "angular_acceleration")
    if axis not in (("y",) if rotation else ("x", "y", "z")):
        raise UserError(f"{where}: axis '{axis}' for {kind} (expected "
                        f"{'y: the model is planar, pitch is about y' if rotation else 'x, y or z'})")
    out = {"source": str(e["source"]), "topic": topic, "kind": kind, "axis": axis,
           "unit": str(e["unit"]), "sign": float(e.get("sign", 1.0)), "where": where}
    if kind == "acceleration":
        out["frame"] = _pick(e, mapping, "frame", AXES_FRAMES, where)
        g_cli = gravity_cli if gravity_cli in GRAVITY else None
        out["gravity"] = _pick(e, mapping, "gravity", GRAVITY, where, g_cli)
        if g_cli and out["gravity"] != g_cli:
            raise UserError(f"{where}: gravity {out['gravity']} declared in the map, "
                            f"--gravity {g_cli} given: drop one")
    if kind == "displacement":
        out["relative_to"] = _pick(e, mapping, "relative_to", (SLED, *IMU_TOPICS), where, SLED)
    unknown = set(e) - {"source", "topic", "kind", "axis", "unit", "sign", "frame", "gravity",
                        "relative_to", "note"}
    if unknown:
        raise UserError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    out["values"] = to_si(record.channel(out["source"]).values * out["sign"], out)
    return out


def to_si(values, e: dict) -> np.ndarray:
    """Source values → SI (m/s², m, rad, rad/s²) for a kinematic channel, refusing a unit
    of another quantity with one line naming the map key."""
    kind, unit = e["kind"], e["unit"]
    table = {"angle": ANGLE_UNITS, "angular_acceleration": ALPHA_UNITS}.get(kind)
    if table is None:
        try:
            return cv.to_si(values, unit, FIELD_OF[kind], f"{e['where']} unit")
        except UserError as err:
            raise UserError(f"{err} [{kind}]") from None
    u = unit.replace(" ", "").lower()
    if u not in table:
        raise UserError(f"{e['where']} unit: '{unit}' is not a unit of {kind} (expected "
                        f"{'deg or rad' if kind == 'angle' else 'rad/s² or deg/s²'})")
    return np.asarray(values, float) * table[u]


def parse(mapping: dict, record, gravity_cli: str = "auto") -> tuple[list, str]:
    """Validated kinematic entries (values in SI, REP-103 axes) and the drive topic."""
    axes = mapping.get("axes")
    if axes not in cv.AXES:
        raise UserError(f"{mapping['_path']}: axes {axes!r} (declare axes: rep103 or sae_j211)")
    entries, seen = [], {}
    for k, e in enumerate(mapping["channels"]):
        ent = _entry(e, k, mapping, record, gravity_cli)
        key = (ent["topic"], ent["kind"], ent["axis"])
        if key in seen:
            raise UserError(f"{ent['where']}: {' '.join(key)} is already mapped from {seen[key]}")
        seen[key] = ent["source"]
        if axes == "sae_j211":                 # rotation about y: y right -> y left negates it
            ent["values"] = cv.j211_to_rep103(ent["axis"], ent["values"])
        entries.append(ent)
    drive = mapping.get("drive_topic")
    if drive not in (SEAT_IMU, CHEST_IMU):
        raise UserError(f"{mapping['_path']}: drive_topic {drive!r} (declare drive_topic: "
                        f"/chest/imu or /seat/imu, the segment that drives the model)")
    if not {("x",), ("z",)} <= {(e["axis"],) for e in entries
                                 if e["topic"] == drive and e["kind"] == "acceleration"}:
        raise UserError(f"{mapping['_path']}: drive_topic {drive} needs acceleration channels "
                        f"on x and z")
    for e in entries:
        ref = e.get("relative_to")
        if ref not in (None, SLED) and (ref == e["topic"] or (ref, "displacement", e["axis"])
                                        not in seen):
            raise UserError(f"{e['where']}: relative_to {ref}: "
                            + ("its own topic" if ref == e["topic"] else
                               f"no {e['axis']} displacement declared on {ref}")
                            + f" (declare relative_to: {SLED} or another segment's topic)")
    return entries, drive


def segment(entries: list, topic: str, t: np.ndarray) -> dict:
    """One segment's topic arrays from its declared channels (all on the grid ``t``)."""
    n, dt = len(t), float(t[1] - t[0])
    own = {(e["kind"], e["axis"]): e for e in entries if e["topic"] == topic}
    notes = []
    alpha = own.get(("angular_acceleration", "y"))
    angle = own.get(("angle", "y"))
    w = None if alpha is None else cv.cumtrapz(alpha["grid"], dt)
    if angle is not None:
        theta = angle["grid"]
    elif w is not None:
        theta = cv.cumtrapz(w, dt)
        notes.append(f"{topic} pitch: the double integral of {alpha['source']} (no angle)")
    else:
        theta = np.zeros(n)
        notes.append(f"{topic} pitch: no angle or angular acceleration declared: upright (0)")
    if w is None:
        w = np.gradient(theta, dt) if angle is not None else np.zeros(n)
    accs = {a: e for (k, a), e in own.items() if k == "acceleration"}
    f_fixed, f_body = specific_force(accs, theta, n)
    disp = {a: (e["grid"], e["relative_to"]) for (k, a), e in own.items() if k == "displacement"}
    quat = np.stack(np.broadcast_arrays(*pitch_quaternion(theta)), axis=-1)
    return {"theta": theta, "rate": w, "lin": f_body, "f_fixed": f_fixed, "quat": quat,
            "disp": disp, "accs": accs, "angle": angle, "alpha": alpha, "notes": notes,
            "measured": [f"linear_acceleration.{a}" for a in accs]}


def specific_force(accs: dict, theta: np.ndarray, n: int):
    """(fixed-axes, body-frame) specific force N×3 from a segment's declared accelerations."""
    f = {}
    for frame in AXES_FRAMES:
        v = np.zeros((n, 3))
        for a, e in accs.items():
            if e["frame"] == frame:
                v[:, "xyz".index(a)] = e["grid"]
                if e["gravity"] == "removed":      # f = a − g⃗, g⃗ = (0, 0, −G) in fixed axes
                    v[:, "xyz".index(a)] += cv.gravity_in_frame(
                        theta if frame == "body" else 0 * theta)[:, "xyz".index(a)]
        f[frame] = v
    body_x, body_z = to_body(theta, f["fixed"][:, 0], f["fixed"][:, 2])
    fixed_x, fixed_z = to_body(-theta, f["body"][:, 0], f["body"][:, 2])
    fixed = f["fixed"] + np.c_[fixed_x, f["body"][:, 1], fixed_z]
    body = f["body"] + np.c_[body_x, f["fixed"][:, 1], body_z]
    return fixed, body


def unmeasured(topic: str, seg: dict) -> list:
    rot = seg["alpha"] is not None or seg["angle"] is not None
    lin = [f"{topic} linear_acceleration.{a}" for a in "xyz" if a not in seg["accs"]]
    ang = [f"{topic} angular_velocity.{a}" for a in ("xz" if rot else "xyz")]
    return lin + ang


def describe(entries: list, drive: str) -> dict:
    """custom_data entries that say what the map declared."""
    chans = {f"{e['topic']} {e['kind']}.{e['axis']}": e["source"] for e in entries}
    decl = {e["source"]: {k: e[k] for k in ("kind", "unit", "frame", "gravity", "relative_to")
                          if k in e} for e in entries}
    return {"channels": json.dumps(chans), "declarations": json.dumps(decl),
            "drive_topic": drive}



HEAD_POINT_NOTE = ("note: the record cannot tell whether the head acceleration is at the head "
                   "CG or at the head anatomical origin: /head/imu takes it as the head CG")


def on_grid(record, entries: list, rate_hz: float | None, drive: str):
    """One uniform grid over the channels' common span; each entry gets ``grid`` values."""
    chans = {e["source"]: record.channel(e["source"]) for e in entries}
    rates = {n: rate_of(c) for n, c in chans.items()}
    src = next(e["source"] for e in entries if e["topic"] == drive and e["kind"] == "acceleration")
    rate = float(rate_hz) if rate_hz else rates[src]
    t0, t1 = common_span(record, chans)
    tg = t0 + np.arange(int(np.floor((t1 - t0) * rate + 1e-6)) + 1) / rate
    for e in entries:
        tc, yc = cv.resample_uniform(float(chans[e["source"]].t[0]), rates[e["source"]],
                                     e["values"], rate)
        e["grid"] = np.interp(tg, tc, yc)
    notes = []
    if len(set(rates.values())) > 1 or rate not in rates.values():
        notes.append("resampled to %g Hz (anti-aliased polyphase FIR) from %s" % (
            rate, ", ".join(f"{n} {r:g} Hz" for n, r in rates.items() if r != rate)))
    return tg, rate, src, notes


def build(record, mapping: dict, gravity_cli: str, rate_hz, time_zero_s):
    """A kinematic record → (t, imus for ``bagio.write_sensor_bag``, custom_data, checks)."""
    entries, drive = parse(mapping, record, gravity_cli)
    tg, rate, drive_src, decisions = on_grid(record, entries, rate_hz, drive)
    decisions = list(record.notes) + decisions
    segs = {tp: segment(entries, tp, tg) for tp in IMU_TOPICS if any(e["topic"] == tp
                                                                    for e in entries)}
    found, notes = ck.run(segs, drive, tg, G)
    gravity = sorted({e["gravity"] for e in entries if "gravity" in e})
    frames = sorted({e["frame"] for e in entries if "frame" in e})
    decisions += [n for s in segs.values() for n in s["notes"]] + notes
    action = (f"accelerations declared gravity {' and '.join(gravity)}, along "
              f"{' and '.join(frames)} axes: linear_acceleration = specific force in each "
              f"segment's frame (pitched by its angle); angular_velocity.y = pitch rate "
              f"(integral of the angular acceleration, else the central difference of the "
              f"angle); orientation = pitch about y in the seat frame")
    decisions.append(action)
    decisions.append(f"checks integrate accelerations filtered SAE J211 CFC "
                     f"{ck.CFC_INTEGRATE:g} (J211's class for integration to displacement; "
                     f"short spikes such as T1 z contact spikes count filtered); topics keep "
                     f"the unfiltered values; displacements are used for the checks only")
    if HEAD_IMU in segs and segs[HEAD_IMU]["accs"]:
        decisions.append(HEAD_POINT_NOTE)
    custom = {"gravity": "/".join(gravity), "gravity_action": action,
              "gravity_reason": "declared in the map", "axes": mapping["axes"],
              "rate_hz": f"{rate:g}", "drive_channel": drive_src, **describe(entries, drive)}
    custom.update(time_zero_entries(time_zero_s, tg[0], tg[-1], decisions))
    custom["record_time_of_first_sample_s"] = f"{tg[0]:.9g}"
    custom[MARK] = json.dumps([u for tp, s in segs.items() for u in unmeasured(tp, s)])
    custom["decisions"] = json.dumps(decisions)
    custom["checks"] = json.dumps([{k: c[k] for k in ("name", "value", "limit", "passed",
                                                       "unit")} for c in found])
    t = tg - tg[0]
    imus = {tp: (t, s["lin"], np.c_[0 * t, s["rate"], 0 * t], FRAMES[tp], s["quat"])
            for tp, s in segs.items()}
    return t, imus, custom, found
