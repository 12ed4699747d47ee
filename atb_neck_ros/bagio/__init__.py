"""rosbag2 MCAP read/write on ``rosbags`` (``Stores.ROS2_JAZZY``), time-aligned arrays per topic.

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
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, \
    QosTime
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from ..errors import UserError

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
RECONSTRUCTION_NOTE = "reconstructed from published peak values; not the original recording"
_T = TYPESTORE.types
_INF = QosTime(2147483647, 4294967295)
QOS_RELIABLE = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.VOLATILE,
                   _INF, _INF, QosLiveliness.AUTOMATIC, _INF, False)
MAX_BAD_FRACTION = 0.01   # isolated bad samples up to this fraction are skipped and counted


@dataclass
class Series:
    """One topic as arrays. ``t`` = header stamps (s); ``values`` per message type:
    Imu: ``lin`` (N×3, m/s²), ``ang`` (N×3, rad/s), ``quat`` (N×4); PointStamped: ``point``
    (N×3, m). ``skipped`` counts isolated bad samples dropped on reading. ``log_ns``: message
    log times, only when read in recorded order."""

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

    @property
    def t_zero(self) -> float | None:
        """Test time zero (impact) in s, from custom_data ``test_time_zero_ns``, if present."""
        v = self.custom.get("test_time_zero_ns")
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
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        a = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                       m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                      for m in msgs], float).reshape(-1, 6)
        return {"force": a[:, :3], "torque": a[:, 3:]}, a
    if msgtype == "sensor_msgs/msg/JointState":
        a = np.array([list(m.position) + list(m.velocity) + list(m.effort) for m in msgs],
                     float)
        n = a.shape[1] // 3 if a.size else 0
        return {"position": a[:, :n], "velocity": a[:, n:2 * n], "effort": a[:, 2 * n:],
                "names": list(msgs[0].name) if msgs else []}, a
    return {"messages": msgs}, None


def _clean(path, topic, t, values, check):
    """Drop isolated NaN / non-increasing samples (counted); refuse a systematically bad one."""
    n = len(t)
    good = np.isfinite(t)
    if check is not None:
        good &= np.all(np.isfinite(check), axis=1)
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


def read_bag(path, topics=None, keep_raw: bool = False, recorded_order: bool = False) -> Bag:
    """Read a rosbag2 bag (directory or .mcap) into arrays; only ``topics`` if given.

    ``recorded_order``: every message as recorded, in log-time order, with its log time
    (a recording of a looped bag: stamps go back at every loop), no sample dropped."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: no such bag")
    custom = {}
    if path.is_dir():
        meta = path / "metadata.yaml"
        if not meta.exists():
            raise UserError(f"{path}: not a rosbag2 bag (no metadata.yaml)")
        try:
            info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
            custom = dict(info.get("custom_data") or {})
        except Exception as e:  # noqa: BLE001 - any metadata defect is the same user error
            raise UserError(f"{meta}: unreadable bag metadata ({e})") from None
    elif path.suffix != ".mcap":
        raise UserError(f"{path}: not a rosbag2 bag (expected a directory or a .mcap file)")
    try:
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
                msgs[conn.topic].append(TYPESTORE.deserialize_cdr(data, conn.msgtype))
    except UserError:
        raise
    except Exception as e:  # noqa: BLE001 - rosbags/mcap raise many types for a bad file
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"{path}: not a readable rosbag2 MCAP bag ({reason})") from None
    bag = Bag(path, present, custom=custom, raw=raw if keep_raw else {})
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


# --- writing ------------------------------------------------------------------------------

def _time(t_s: float):
    ns = int(round(t_s * 1e9))
    return _T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _header(t_s, frame):
    return _T["std_msgs/msg/Header"](stamp=_time(t_s), frame_id=frame)


def _vec(v):
    return _T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def imu_msg(t_s, frame, lin, ang=(0.0, 0.0, 0.0), quat=(0.0, 0.0, 0.0, 1.0),
            lin_var=None, ang_var=None, orientation_known=False):
    """sensor_msgs/Imu per REP-145: covariance[0] = −1 marks a quantity not provided."""
    def cov(var):
        c = np.zeros(9)
        if var is None:
            c[0] = -1.0
        else:
            c[0] = c[4] = c[8] = var
        return c
    q = _T["geometry_msgs/msg/Quaternion"](x=float(quat[0]), y=float(quat[1]),
                                            z=float(quat[2]), w=float(quat[3]))
    return _T["sensor_msgs/msg/Imu"](
        header=_header(t_s, frame), orientation=q,
        orientation_covariance=cov(0.0 if orientation_known else None),
        angular_velocity=_vec(ang), angular_velocity_covariance=cov(ang_var),
        linear_acceleration=_vec(lin), linear_acceleration_covariance=cov(lin_var))


def point_msg(t_s, frame, p):
    return _T["geometry_msgs/msg/PointStamped"](
        header=_header(t_s, frame),
        point=_T["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2])))


def wrench_msg(t_s, frame, force, torque):
    return _T["geometry_msgs/msg/WrenchStamped"](
        header=_header(t_s, frame),
        wrench=_T["geometry_msgs/msg/Wrench"](force=_vec(force), torque=_vec(torque)))


def joint_state_msg(t_s, names, pos, vel, eff):
    return _T["sensor_msgs/msg/JointState"](
        header=_header(t_s, ""), name=list(names), position=np.asarray(pos, float),
        velocity=np.asarray(vel, float), effort=np.asarray(eff, float))


class BagWriter:
    """Write a rosbag2 MCAP bag; refuses to overwrite. ``write`` takes rosbags messages or
    raw CDR bytes. Use as a context manager so an interrupted write still closes the bag."""

    def __init__(self, path, custom: dict | None = None):
        self.path = Path(path)
        if self.path.exists():
            raise UserError(f"{self.path}: already exists; refusing to overwrite")
        self._w = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        for k, v in (custom or {}).items():
            self._w.set_custom_data(k, str(v))
        self._conns = {}
        self._w.open()

    def add_topic(self, topic, msgtype, qos=QOS_RELIABLE):
        if topic not in self._conns:
            self._conns[topic] = self._w.add_connection(
                topic, msgtype, typestore=TYPESTORE, offered_qos_profiles=[qos])
        return self._conns[topic]

    def write(self, topic, msgtype, log_ns: int, msg):
        conn = self.add_topic(topic, msgtype)
        data = msg if isinstance(msg, (bytes, bytearray, memoryview)) else \
            TYPESTORE.serialize_cdr(msg, msgtype)
        self._w.write(conn, int(log_ns), data)

    def close(self):
        self._w.close()
        _mark_jazzy(self.path / "metadata.yaml")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _mark_jazzy(meta: Path) -> None:
    """rosbags writes ``ros_distro: rosbags``; rosbag2 on Jazzy writes ``jazzy``, and other
    rosbag2 tools read the field as the bag's origin (issue "first hour", item 5)."""
    if meta.is_file():
        text = meta.read_text()
        if "ros_distro: rosbags" in text:
            meta.write_text(text.replace("ros_distro: rosbags", "ros_distro: jazzy"))


def copy_raw(src: Bag, dst: BagWriter, topics=None):
    """Copy topics of a bag read with ``keep_raw=True`` through unchanged (CDR bytes)."""
    for name, items in src.raw.items():
        if topics is not None and name not in topics:
            continue
        for log_ns, data in items:
            dst.write(name, src.topics[name], log_ns, data)


def write_sensor_bag(path, imus: dict, points: dict | None = None, custom: dict | None = None,
                     lin_var=None, ang_var=None):
    """Write IMU and point topics from arrays (the synthetic bags and tests use this).

    ``imus``: topic -> (t s, lin N×3 m/s², ang N×3 rad/s or None, frame);
    ``points``: topic -> (t s, xyz N×3 m, frame). Log time = header stamp.
    """
    with BagWriter(path, custom) as w:
        for topic, (t, lin, ang, frame) in imus.items():
            ang = np.zeros_like(lin) if ang is None else ang
            for tk, lk, ak in zip(np.asarray(t).tolist(), np.asarray(lin).tolist(),
                                  np.asarray(ang).tolist()):
                w.write(topic, "sensor_msgs/msg/Imu", int(round(tk * 1e9)),
                        imu_msg(tk, frame, lk, ak, lin_var=lin_var, ang_var=ang_var))
        for topic, (t, xyz, frame) in (points or {}).items():
            for tk, pk in zip(np.asarray(t).tolist(), np.asarray(xyz).tolist()):
                w.write(topic, "geometry_msgs/msg/PointStamped", int(round(tk * 1e9)),
                        point_msg(tk, frame, pk))
