"""Reading rosbag2 MCAP bags (``rosbags``, ``Stores.ROS2_JAZZY``) into time-aligned arrays per topic.

Reading accepts a bag directory (metadata.yaml + .mcap) or a single ``.mcap`` file. Every
problem is one :class:`~atb_neck_ros.errors.UserError` sentence naming the file: not a bag,
truncated, a missing topic (with the topics present), an empty topic, stamps that go backwards,
NaN samples (isolated ones are skipped and counted instead).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..errors import UserError
from . import cdr, chunks, recover
RECONSTRUCTION_NOTE = "reconstructed from published peak values; not the original recording"
MAX_BAD_FRACTION = 0.01   # isolated bad samples up to this fraction are skipped and counted
_C_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)     # metadata we or rosbag2 wrote


@dataclass
class Series:
    """One topic as arrays. ``t`` = header stamps (s); ``values`` per message type:
    Imu: ``lin`` (N×3, m/s²), ``ang`` (N×3, rad/s), ``quat`` (N×4); PointStamped: ``point``
    (N×3, m); Vector3Stamped: ``vector`` (N×3). ``skipped`` counts isolated bad samples
    dropped on reading. ``log_ns``: message log times, only when read in recorded order."""

    topic: str
    msgtype: str
    t: np.ndarray
    values: dict
    skipped: int = 0
    frame_id: str = ""
    log_ns: np.ndarray | None = None

    def __len__(self):
        return len(self.t)


@dataclass
class Bag:
    path: Path
    topics: dict                 # name -> msgtype
    series: dict = field(default_factory=dict)
    custom: dict = field(default_factory=dict)
    raw: dict = field(default_factory=dict)       # name -> list of (log ns, cdr bytes)

    def meta(self, key: str):
        """custom_data ``key``, or for a recording of a played bag the source's
        (``source.<key>``: ``record --source``, ``replay``), or None."""
        v = self.custom.get(key)
        return self.custom.get(f"source.{key}") if v in (None, "") else v

    @property
    def t_zero(self) -> float | None:
        """Test time zero (impact) in s, from custom_data ``test_time_zero_ns`` (a recording:
        its source bag's; the recorded stamps are the source's), if present."""
        v = self.meta("test_time_zero_ns")
        return int(v) * 1e-9 if v not in (None, "") else None

    def get(self, topic: str) -> Series:
        if topic not in self.series:
            present = ", ".join(sorted(self.topics)) or "none"
            raise UserError(f"{self.path}: topic {topic} not in the bag (topics present: "
                            f"{present})")
        return self.series[topic]


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _convert(topic, msgtype, msgs):
    if msgtype == "sensor_msgs/msg/Imu":
        a = np.array([[m.linear_acceleration.x, m.linear_acceleration.y,
                       m.linear_acceleration.z, m.angular_velocity.x, m.angular_velocity.y,
                       m.angular_velocity.z, m.orientation.x, m.orientation.y,
                       m.orientation.z, m.orientation.w] for m in msgs], float).reshape(-1, 10)
        return {"lin": a[:, 0:3], "ang": a[:, 3:6], "quat": a[:, 6:10]}, a[:, 0:6]
    if msgtype == "geometry_msgs/msg/PointStamped":
        a = np.array([[m.point.x, m.point.y, m.point.z] for m in msgs], float).reshape(-1, 3)
        return {"point": a}, a
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        a = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in msgs], float).reshape(-1, 3)
        return {"vector": a}, a
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        a = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                       m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                      for m in msgs], float).reshape(-1, 6)
        return {"force": a[:, :3], "torque": a[:, 3:]}, a
    if msgtype == "sensor_msgs/msg/JointState":
        a = np.array([list(m.position) + list(m.velocity) + list(m.effort) for m in msgs],
                     float)
        n = a.shape[1] // 3 if a.size else 0
        a = a.reshape(len(msgs), 3 * n)            # also for a topic with no messages
        return {"position": a[:, :n], "velocity": a[:, n:2 * n], "effort": a[:, 2 * n:],
                "names": list(msgs[0].name) if msgs else []}, a
    return {"messages": msgs}, None


def _convert_array(msgtype, arr, lay):
    """``_convert`` for a topic decoded as one structured array (bagio.cdr)."""
    def f(name, n):
        return np.array(arr[name], float).reshape(-1, n)
    if msgtype == "sensor_msgs/msg/Imu":
        v = {"lin": f("linear_acceleration", 3), "ang": f("angular_velocity", 3),
             "quat": f("orientation", 4)}
        return v, np.hstack([v["lin"], v["ang"]])
    if msgtype == "geometry_msgs/msg/PointStamped":
        v = {"point": f("point", 3)}
        return v, v["point"]
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        v = {"vector": f("vector", 3)}
        return v, v["vector"]
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        v = {"force": f("force", 3), "torque": f("torque", 3)}
        return v, np.hstack([v["force"], v["torque"]])
    n = len(lay.names)
    v = {"position": f("position", n), "velocity": f("velocity", n), "effort": f("effort", n)}
    return dict(v, names=list(lay.names)), np.hstack([v["position"], v["velocity"],
                                                      v["effort"]])


def mcap_file(path: Path):
    if path.is_file():
        return path
    files = sorted(path.glob("*.mcap"))
    return files[0] if len(files) == 1 else None


class _Fallback(Exception):
    """A topic changed layout part-way: read the bag with rosbags instead."""


def _read_fast(path, topics, keep_raw):
    """Read an indexed MCAP file chunk by chunk (bagio.chunks): fixed-layout topics are
    decoded per chunk into their arrays (bagio.cdr), so only the numbers stay in memory;
    other topics are deserialised by rosbags from the same bytes. Returns (present
    {topic: msgtype}, decoded {topic: (t, values, check, frame)}, msgs {topic: [msg]},
    raw {topic: [(log ns, bytes)]}), or None to read the bag with rosbags."""
    f = mcap_file(path)
    if f is None:
        return None
    try:
        it = chunks.iter_chunks(f, None if topics is None else set(topics))
        present = next(it)
        wanted = [t for t in present if topics is None or t in topics]
        lays, pieces, generic = {}, {t: [] for t in wanted}, set()
        raw = {t: [] for t in wanted}
        for got in it:
            for name, (log, data) in got.items():
                mt = present[name]
                if keep_raw:
                    raw[name].append((log, [bytes(r) for r in data]))
                if name not in generic and isinstance(data, np.ndarray):
                    if name not in lays:
                        lays[name] = cdr.layout_of(mt, data[0])
                    arr = lays[name].decode(data) if lays[name] is not None else None
                    if arr is not None:       # keep only the numbers (flat memory)
                        pieces[name].append((log, cdr.stamps(arr),
                                             _convert_array(mt, arr, lays[name])[0]))
                        continue
                if pieces[name] and name not in generic:
                    raise _Fallback(name)          # decoded so far, now another layout
                generic.add(name)
                pieces[name].append((log, data))
    except (chunks.Unsupported, _Fallback):
        return None
    decoded, msgs, raws = {}, {}, {}
    for name in wanted:
        ps = pieces.pop(name)
        log = np.concatenate([p[0] for p in ps]) if ps else np.zeros(0, np.int64)
        order = np.argsort(log, kind="stable")
        if keep_raw:
            flat = [(n, b) for lg, bs in raw[name] for n, b in zip(lg.tolist(), bs)]
            raws[name] = [flat[i] for i in order.tolist()]
        if name in generic or not ps:
            flat = [bytes(r) for p in ps for r in p[1]]
            msgs[name] = [_typestore().deserialize_cdr(flat[i], present[name])
                          for i in order.tolist()]
            continue
        in_order = bool((np.diff(log) >= 0).all())

        def joined(arrays):
            a = np.concatenate(arrays)
            return a if in_order else a[order]
        t = joined([p[1] for p in ps])
        values = {k: (joined([p[2][k] for p in ps]) if isinstance(v, np.ndarray) else v)
                  for k, v in ps[0][2].items()}
        del ps
        decoded[name] = (t, values, _checked(present[name], values), lays[name].frame_id)
    return present, decoded, msgs, raws


def _checked(msgtype, values):
    """The columns ``_clean`` checks for NaN, as ``_convert`` returns them."""
    keys = {"sensor_msgs/msg/Imu": ("lin", "ang"), "geometry_msgs/msg/PointStamped": ("point",),
            "geometry_msgs/msg/Vector3Stamped": ("vector",),
            "geometry_msgs/msg/WrenchStamped": ("force", "torque"),
            "sensor_msgs/msg/JointState": ("position", "velocity", "effort")}[msgtype]
    return np.hstack([values[k] for k in keys])


def _clean(path, topic, t, values, check):
    """Drop isolated NaN / non-increasing samples (counted); refuse a systematically bad one."""
    n = len(t)
    good = np.isfinite(t)
    if check is not None:
        good &= np.all(np.isfinite(check), axis=1)
    if good.all() and (n < 2 or (np.diff(t) > 0).all()):
        return t, values, 0              # the usual case, without the per-sample loop
    keep = np.zeros(n, bool)
    last = -math.inf
    for i in np.flatnonzero(good):       # stamps must increase strictly
        if t[i] > last:
            keep[i] = True
            last = t[i]
    bad = n - int(keep.sum())
    if bad and bad > max(1, MAX_BAD_FRACTION * n):
        nan = n - int(good.sum())
        what = f"{nan} NaN samples" if nan >= bad / 2 else "stamps that go backwards"
        raise UserError(f"{path}: topic {topic} has {what} ({bad} of {n} samples bad)")
    if bad:
        values = {k: (v[keep] if isinstance(v, np.ndarray) else
                      ([m for m, k_ in zip(v, keep) if k_] if k == "messages" else v))
                  for k, v in values.items()}
    return t[keep], values, bad


def _typestore():
    """rosbags' Jazzy type store, for messages without a fixed layout (importing it costs
    0.2-0.3 s: only a bag with such a topic pays it)."""
    from .typestore import TYPESTORE
    return TYPESTORE


def read_bag(path, topics=None, keep_raw: bool = False, recorded_order: bool = False) -> Bag:
    """Read a rosbag2 bag (directory or .mcap) into arrays; only ``topics`` if given.

    ``recorded_order``: every message as recorded, in log-time order, with its log time
    (a recording of a looped bag: stamps go back at every loop), no sample dropped."""
    path = Path(path)
    damaged = recover.read_damaged(path, read_bag, topics=topics, keep_raw=keep_raw,
                                   recorded_order=recorded_order)
    if damaged is not None:              # a recording its writer left open: recovered copy
        return damaged
    if not path.exists():
        raise UserError(f"{path}: no such bag")
    custom = {}
    if path.is_dir():
        meta = path / "metadata.yaml"
        if not meta.exists():
            raise UserError(f"{path}: not a rosbag2 bag (no metadata.yaml)")
        try:
            info = yaml.load(meta.read_text(), Loader=_C_LOADER)["rosbag2_bagfile_information"]
            custom = dict(info.get("custom_data") or {})
        except Exception as e:  # noqa: BLE001 - any metadata defect is the same user error
            raise UserError(f"{meta}: unreadable bag metadata ({e})") from None
    elif path.suffix != ".mcap":
        raise UserError(f"{path}: not a rosbag2 bag (expected a directory or a .mcap file)")
    decoded = {}           # topic -> (t, values, check, frame): fixed-layout CDR arrays
    try:
        # recorded order needs every message's log time: the per-message path keeps them
        fast = None if recorded_order else _read_fast(path, topics, keep_raw)
        if fast is not None:
            present, decoded, msgs, raw = fast
        else:
            from rosbags.rosbag2 import Reader     # here: 0.15 s, for bags off the array path
            with Reader(path) as reader:
                present = {c.topic: c.msgtype for c in reader.connections}
                wanted = set(present) if topics is None else set(topics) & set(present)
                conns = [c for c in reader.connections if c.topic in wanted]
                msgs = {name: [] for name in wanted}
                raw = {name: [] for name in wanted}
                logs = {name: [] for name in wanted}
                for conn, log_ns, data in reader.messages(connections=conns):
                    logs[conn.topic].append(log_ns)
                    if keep_raw:
                        raw[conn.topic].append((log_ns, bytes(data)))
                    msgs[conn.topic].append(_typestore().deserialize_cdr(data, conn.msgtype))
    except UserError:
        raise
    except Exception as e:  # noqa: BLE001 - rosbags/mcap raise many types for a bad file
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"{path}: not a readable rosbag2 MCAP bag ({reason})") from None
    bag = Bag(path, present, custom=custom, raw=raw if keep_raw else {})
    for name, (t, values, check, frame) in decoded.items():
        t, values, skipped = _clean(path, name, t, values, check)
        bag.series[name] = Series(name, present[name], t, values, skipped, frame)
    for name, ms in msgs.items():
        mt = present[name]
        has_header = bool(ms) and hasattr(ms[0], "header")
        t = np.array([_stamp(m) for m in ms], float) if has_header else np.array([])
        values, check = _convert(name, mt, ms)
        skipped = 0
        if has_header and not recorded_order:
            t, values, skipped = _clean(path, name, t, values, check)
        frame = ms[0].header.frame_id if has_header else ""
        bag.series[name] = Series(name, mt, t, values, skipped, frame,
                                  np.array(logs[name], np.int64) if recorded_order else None)
    return bag


def read_drive(path, topic: str):
    """(bag, t s, f N×3 m/s²) for the drive topic, with the checks every command needs."""
    bag = read_bag(path)
    s = bag.get(topic)
    if s.msgtype != "sensor_msgs/msg/Imu":
        raise UserError(f"{path}: drive topic {topic} is {s.msgtype}, not sensor_msgs/msg/Imu")
    if len(s) < 2:
        raise UserError(f"{path}: drive topic {topic} has {len(s)} usable samples")
    return bag, s.t, s.values["lin"]
