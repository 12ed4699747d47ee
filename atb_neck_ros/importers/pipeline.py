"""`atb-neck import`: a lab record (ISO-MME, TDMS, CSV) → a bag with the docs/design.md §3 topics.

The steps, each recorded in the bag's ``custom_data``: detect the format; read it with its
library; map source channels to topic fields (a YAML map, or for ISO-MME the default map the
channel codes imply); units → SI; SAE J211 axes → REP-103; one uniform rate; gravity; test
time zero; write.

Map (YAML)::

    axes: sae_j211            # or rep103: the axes the source channels are in
    time_zero_s: 0.0          # optional: record time of test time zero (impact)
    time_column: t            # CSV: the time column (default: the first); TDMS: a channel
    time_unit: s              # CSV: s, ms or us
    channels:
      - {source: seat_z, topic: /seat/imu, field: linear_acceleration.z, unit: g}
      - {source: head_q, topic: /head/imu, field: angular_velocity.y, unit: deg/s, sign: -1}

``sign`` multiplies the source value before the axes conversion; ``unit`` is needed where
the source does not state one (CSV). A map whose channels carry ``kind`` (acceleration along
fixed or body axes, angle, angular acceleration, displacement) is a kinematic map: see
:mod:`.kinematics` and its checks, :mod:`.checks`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml

from ..errors import UserError
from ..messages import INPUT_TOPICS
from ..analysis.evaluation.unmeasured import MARK as UNMEASURED
from ..model import G
from . import conventions as cv
from . import kinematics
from .record import FRAMES, Record, common_span, rate_of, time_zero_entries
from ..topics import CHEST_IMU, HEAD_IMU, SEAT_IMU

FIELDS = {"sensor_msgs/msg/Imu": ("linear_acceleration", "angular_velocity"),
          "geometry_msgs/msg/PointStamped": ("point",)}
DRIVES = (SEAT_IMU, CHEST_IMU)          # a drive is one of these, linear_acceleration.z
VERTICAL = DRIVES                             # non-rotating bodies: gravity is along their z
IMPACT_G = 2.0           # without a time zero, pre-impact ends where |drive z| first exceeds it


def detect_format(path: Path) -> str:
    from . import isomme
    if not path.exists():
        raise UserError(f"{path}: no such file or directory")
    if isomme.is_isomme(path):
        return "iso-mme"
    suffix = path.suffix.lower()
    if suffix == ".tdms":
        return "tdms"
    if suffix in (".csv", ".txt", ".tsv"):
        return "csv"
    raise UserError(f"{path}: not an ISO-MME record (.mme, its directory or zip), a TDMS "
                    f"file (.tdms) or a CSV file (.csv)")


def load_map(path) -> dict:
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise UserError(f"{path}: unreadable map ({str(e).splitlines()[0]})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("channels"), list):
        raise UserError(f"{path}: a map needs a 'channels' list (see `atb-neck import -h`)")
    doc["_path"] = str(path)
    return doc


def read_record(path: Path, fmt: str, mapping: dict | None) -> Record:
    m = mapping or {}
    if fmt == "iso-mme":
        from . import isomme
        return isomme.read(path)
    if fmt == "tdms":
        from . import tdms
        return tdms.read(path, time_channel=m.get("time_column"))
    from . import csv
    return csv.read(path, time_column=m.get("time_column"), time_unit=m.get("time_unit", "s"))


def _entries(mapping: dict | None, record: Record) -> tuple[list, str]:
    """Validated map entries and the map's description for custom_data."""
    if mapping is None:
        if record.default_map is None:
            raise UserError(f"{record.source}: a {record.format} record needs --map MAP.yaml "
                            f"naming its channels (channels: "
                            f"{', '.join(sorted(record.channels)[:30])})")
        entries, desc = record.default_map, "default (ISO-MME channel codes)"
    else:
        entries, desc = mapping["channels"], mapping["_path"]
    seen = {}
    out = []
    for k, e in enumerate(entries):
        where = f"map entry {k + 1}"
        if not isinstance(e, dict) or not {"source", "topic", "field"} <= set(e):
            raise UserError(f"{where}: needs source, topic and field")
        if e.get("ambiguous"):
            raise UserError(f"{record.source}: several channels for {e['topic']} {e['field']}: "
                            f"{', '.join(e['ambiguous'])}; name one in a --map")
        topic, field = str(e["topic"]), str(e["field"])
        if topic not in INPUT_TOPICS:
            raise UserError(f"{where}: topic {topic} is not a docs/design.md §3 input topic "
                            f"({', '.join(INPUT_TOPICS)})")
        kind, _, axis = field.partition(".")
        if kind not in FIELDS[INPUT_TOPICS[topic]] or axis not in ("x", "y", "z"):
            allowed = ", ".join(f"{f}.x|y|z" for f in FIELDS[INPUT_TOPICS[topic]])
            raise UserError(f"{where}: field {field} of {topic} (expected {allowed})")
        if (topic, field) in seen:
            raise UserError(f"{where}: {topic} {field} is already mapped from "
                            f"{seen[topic, field]}")
        seen[topic, field] = e["source"]
        record.channel(str(e["source"]))          # names the channels present if absent
        out.append({"source": str(e["source"]), "topic": topic, "kind": kind, "axis": axis,
                    "unit": e.get("unit"), "sign": float(e.get("sign", 1.0)),
                    "note": e.get("note")})
    return out, desc


def _apply_gravity(topics: dict, source: str, n: int, rate: float) -> str:
    """With gravity removed in the source, add it back (non-rotating bodies along +z, the head
    in its frame by its integrated pitch); returns what was done."""
    if source == "removed":
        lifted = [name for name in VERTICAL if name in topics
                  and "linear_acceleration.z" in topics[name]["measured"]]
        action = (f"added 1 G along the seat frame's +z "
                  f"({', '.join(FRAMES[name] for name in lifted)})")
        for name in lifted:
            topics[name]["linear_acceleration"][:, 2] += G
        if HEAD_IMU in topics and "linear_acceleration" in topics[HEAD_IMU]:
            head = topics[HEAD_IMU]
            phi = np.zeros(n)
            if "angular_velocity.y" in head["measured"]:
                w = head["angular_velocity"][:, 1]
                phi = cv.cumtrapz(w, 1.0 / rate)
                action += (f"; head: gravity rotated into the head frame by its integrated "
                           f"pitch (upright at the first sample; max {np.degrees(np.abs(phi)).max():.2f} deg)")
            else:
                action += "; head: along its +z (no head pitch rate to rotate it)"
            grav = cv.gravity_in_frame(phi)
            for k, a in enumerate("xyz"):
                if f"linear_acceleration.{a}" in head["measured"]:
                    head["linear_acceleration"][:, k] += grav[:, k]
    else:
        action = "kept (the record is specific force)"
    return action


def build_topics(record: Record, entries: list, axes: str, rate_hz: float | None,
                 gravity: str, time_zero_s: float | None):
    """Arrays per topic on one uniform time grid, and the decisions taken (pure: no I/O).

    Returns ``(t, topics, custom)``: ``t`` bag time (s, 0 at the first common sample);
    ``topics``: topic -> {kind: N×3 array, 'measured': set of 'kind.axis'}; ``custom``: the
    decisions for custom_data.
    """
    decisions = list(record.notes)
    drives = [e for e in entries if e["topic"] in DRIVES and e["kind"] == "linear_acceleration"
              and e["axis"] == "z"]
    if not drives:
        mapped = ", ".join(f"{e['topic']} {e['kind']}.{e['axis']}<-{e['source']}"
                           for e in entries) or "nothing"
        raise UserError(f"{record.source}: no drive channel (/seat/imu or /chest/imu "
                        f"linear_acceleration.z); mapped: {mapped}; record channels: "
                        f"{', '.join(sorted(record.channels)[:30])}")
    drive = next((e for e in drives if e["topic"] == SEAT_IMU), drives[0])
    chans = {e["source"]: record.channel(e["source"]) for e in entries}
    rates = {n: rate_of(c) for n, c in chans.items()}
    rate = float(rate_hz) if rate_hz else rates[drive["source"]]
    if len(set(rates.values())) > 1 or rate not in rates.values():
        decisions.append("resampled to %g Hz (anti-aliased polyphase FIR) from %s" % (
            rate, ", ".join(f"{n} {r:g} Hz" for n, r in rates.items() if r != rate)))
    t_start, t_end = common_span(record, chans)
    n = int(np.floor((t_end - t_start) * rate + 1e-6)) + 1
    tg = t_start + np.arange(n) / rate
    topics = {}
    for e in entries:
        ch = chans[e["source"]]
        unit = e["unit"] if e["unit"] is not None else ch.unit
        if not unit:
            raise UserError(f"{e['source']}: the record states no unit; give 'unit' in the map")
        v = cv.to_si(ch.values * e["sign"], unit, e["kind"], e["source"])
        if axes == "sae_j211":
            v = cv.j211_to_rep103(e["axis"], v)
        tc, yc = cv.resample_uniform(float(ch.t[0]), rates[e["source"]], v, rate)
        topic = topics.setdefault(e["topic"], {"measured": set()})
        arr = topic.setdefault(e["kind"], np.zeros((n, 3)))
        arr[:, "xyz".index(e["axis"])] = np.interp(tg, tc, yc)
        topic["measured"].add(f"{e['kind']}.{e['axis']}")
        if e.get("note"):
            decisions.append(e["note"])
    unmeasured = []                 # written as 0 to keep the layout, marked (custom_data)
    for name, tp in topics.items():
        for kind in FIELDS[INPUT_TOPICS[name]]:
            missing = [f"{kind}.{a}" for a in "xyz" if f"{kind}.{a}" not in tp["measured"]]
            unmeasured += [f"{name} {m}" for m in missing]
            if kind in tp and missing:
                decisions.append(f"{name} {', '.join(missing)} not in the record: written as 0 "
                                 f"and marked as not measured")
    # pre-impact: before test time zero, else before the drive first exceeds IMPACT_G
    z_drive = topics[drive["topic"]]["linear_acceleration"][:, 2] / G
    if time_zero_s is not None and t_start < time_zero_s <= t_end:
        pre = tg < time_zero_s
    else:
        hit = np.flatnonzero(np.abs(z_drive) > IMPACT_G)
        pre = np.arange(n) < (hit[0] if hit.size else n)
    vertical = {f"{name} z": topics[name]["linear_acceleration"][pre, 2] / G for name in VERTICAL
                if name in topics and "linear_acceleration.z" in topics[name]["measured"]}
    g = cv.decide_gravity(vertical, gravity)
    action = _apply_gravity(topics, g.source, n, rate)
    decisions.append(f"gravity {g.source} in the source: {action}")
    custom = {"gravity": g.source, "gravity_action": action, "gravity_reason": g.reason,
              "axes": axes, "rate_hz": f"{rate:g}", "drive_channel": drive["source"]}
    custom.update(time_zero_entries(time_zero_s, t_start, t_end, decisions))
    custom["record_time_of_first_sample_s"] = f"{t_start:.9g}"
    custom[UNMEASURED] = json.dumps(unmeasured)
    custom["decisions"] = json.dumps(decisions)
    return tg - t_start, topics, custom


def import_record(src, out, map_path=None, gravity: str = "auto",
                  rate_hz: float | None = None) -> dict:
    """Read ``src``, convert, write the bag ``out``; returns a summary (also in custom_data)."""
    from .. import bagio
    src, out = Path(src), Path(out)
    if out.exists():
        raise UserError(f"{out}: already exists; refusing to overwrite")
    fmt = detect_format(src)
    mapping = load_map(map_path) if map_path else None
    record = read_record(src, fmt, mapping)
    tz = (mapping or {}).get("time_zero_s")
    tz_note = "from the map" if tz is not None else record.time_zero_note
    tz = float(tz) if tz is not None else record.time_zero_s
    if kinematics.is_kinematic(mapping):
        t, imus, custom, checks = kinematics.build(record, mapping, gravity, rate_hz, tz)
        custom = {"source": str(src), "format": fmt, "map": mapping["_path"], **custom}
        points = {}
    else:
        t, imus, points, custom = _convert(record, mapping, gravity, rate_hz, tz)
        custom = {"source": str(src), "format": fmt, **custom}
        checks = []
    if "test_time_zero_ns" in custom:
        custom["test_time_zero"] = tz_note
    # covariance unknown (all zeros, REP-145) for what was measured
    bagio.write_sensor_bag(out, imus, points, custom, lin_var=0.0, ang_var=0.0)
    return {"output": str(out), "format": fmt, "topics": sorted([*imus, *points]),
            "samples": len(t),
            **{k: v for k, v in custom.items() if k not in ("decisions", UNMEASURED, "checks")},
            "unmeasured": json.loads(custom[UNMEASURED]),
            "decisions": json.loads(custom["decisions"]), "checks": checks}


def _convert(record, mapping, gravity, rate_hz, tz):
    """A channel map's record → (t, imus, points, custom) for ``bagio.write_sensor_bag``."""
    entries, map_desc = _entries(mapping, record)
    axes = (mapping or {}).get("axes", record.axes)
    if axes not in cv.AXES:
        raise UserError(f"{map_desc}: say which axes the channels are in: 'axes: sae_j211' "
                        f"(x forward, y right, z down: ISO-MME, SAE J211) or 'axes: rep103' "
                        f"(x forward, y left, z up)" if axes is None else
                        f"{map_desc}: axes '{axes}' (expected sae_j211 or rep103)")
    t, topics, custom = build_topics(record, entries, axes, rate_hz, gravity, tz)
    custom = {"map": map_desc,
              "channels": json.dumps({f"{e['topic']} {e['kind']}.{e['axis']}": e["source"]
                                      for e in entries}), **custom}
    imus = {name: (t, tp.get("linear_acceleration", np.zeros((len(t), 3))),
                   tp.get("angular_velocity"), FRAMES[name])
            for name, tp in topics.items() if INPUT_TOPICS[name] == "sensor_msgs/msg/Imu"}
    points = {name: (t, tp["point"], FRAMES[name]) for name, tp in topics.items()
              if INPUT_TOPICS[name] == "geometry_msgs/msg/PointStamped"}
    return t, imus, points, custom
