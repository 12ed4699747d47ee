"""Writing rosbag2 MCAP bags: :class:`BagWriter` (on rosbags' ``Writer``, with the MCAP file
itself written by ``chunks.OrderedStorage``) and the message builders.

What a strict reader accepts: messages in log-time order within
and across chunks, chunk / data-section / summary CRCs, ``ros_distro: jazzy``, and log times
on a real clock. A bag of relative stamps (a reconstruction, a synthetic bag, an imported
record whose clock starts at 0) keeps its stamps and gets log time = stamp + ``LOG_EPOCH_NS``
(2000-01-01T00:00:00Z), said in its custom_data ``log_time_offset_ns``; a recording's log
time is its receipt time (the system clock).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, \
    QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2 import writer as _rosbags_writer
from rosbags.rosbag2.metadata import dump_qos_v9

from ..errors import UserError
from . import cdr, chunks
from .typestore import TYPESTORE

_T = TYPESTORE.types
_INF = QosTime(2147483647, 4294967295)
QOS_RELIABLE = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.VOLATILE,
                   _INF, _INF, QosLiveliness.AUTOMATIC, _INF, False)
_C_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
LOG_EPOCH_NS = 946_684_800 * 1_000_000_000    # 2000-01-01T00:00:00Z: log time of stamp 0
RELATIVE_BELOW_S = 946_684_800.0               # stamps before 2000 are relative (from 0)


def log_offset_for(t_s) -> int:
    """Log time minus stamp (ns) for a bag of stamps ``t_s``: ``LOG_EPOCH_NS`` for relative
    stamps, 0 for stamps already on a real clock."""
    t = np.asarray(t_s, float)
    return LOG_EPOCH_NS if not len(t) or float(np.nanmax(t)) < RELATIVE_BELOW_S else 0


class _CYAML:
    """``ruamel.yaml.YAML(typ="safe")`` as rosbags' writer uses it (``default_flow_style``,
    ``dump(data, stream)``), on PyYAML's C emitter. rosbags dumps each connection's QoS
    through ruamel's pure-Python emitter: most of the metadata cost of a ``simulate`` here
    (cProfile), for the same data (test/bags/test_bag_metadata.py reads it)."""

    def __init__(self, typ="safe"):
        self.default_flow_style = False

    def dump(self, data, stream):
        stream.write(yaml.dump(data, Dumper=_C_DUMPER,
                               default_flow_style=self.default_flow_style, sort_keys=False))


@contextlib.contextmanager
def _c_yaml():
    """rosbags' writer module on the C emitter, for one call (not for the whole process)."""
    saved, _rosbags_writer.YAML = _rosbags_writer.YAML, _CYAML
    try:
        yield
    finally:
        _rosbags_writer.YAML = saved


def _time(t_s: float):
    ns = int(round(t_s * 1e9))
    return _T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def header_msg(t_s, frame):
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
        header=header_msg(t_s, frame), orientation=q,
        orientation_covariance=cov(0.0 if orientation_known else None),
        angular_velocity=_vec(ang), angular_velocity_covariance=cov(ang_var),
        linear_acceleration=_vec(lin), linear_acceleration_covariance=cov(lin_var))


def point_msg(t_s, frame, p):
    return _T["geometry_msgs/msg/PointStamped"](
        header=header_msg(t_s, frame),
        point=_T["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2])))


def wrench_msg(t_s, frame, force, torque):
    return _T["geometry_msgs/msg/WrenchStamped"](
        header=header_msg(t_s, frame),
        wrench=_T["geometry_msgs/msg/Wrench"](force=_vec(force), torque=_vec(torque)))


def joint_state_msg(t_s, names, pos, vel, eff):
    return _T["sensor_msgs/msg/JointState"](
        header=header_msg(t_s, ""), name=list(names), position=np.asarray(pos, float),
        velocity=np.asarray(vel, float), effort=np.asarray(eff, float))


class BagWriter:
    """Write a rosbag2 MCAP bag; refuses to overwrite. ``write`` takes rosbags messages or
    raw CDR bytes. Use as a context manager: on success the bag is closed, on an exception it
    is removed (nothing partial is left looking like a bag).

    Messages are held and written in log-time order (``chunks.OrderedStorage``): each topic
    must be written in log-time order; topics may come one after another or interleaved.
    Held messages go to disk once a chunk's worth is earlier than every topic's last log
    time, and at :meth:`flush` / close.

    ``atomic`` (default): the bag is written under a hidden temporary name beside ``path`` and
    renamed to ``path`` when closed. A recorder passes ``atomic=False`` and calls
    :meth:`flush` and :meth:`write_metadata` periodically instead, so a writer that dies leaves
    a recording ``atb-neck reindex`` recovers up to the last flush. Disk errors (unwritable
    directory, disk full) are one-line :class:`UserError`.
    """

    def __init__(self, path, custom: dict | None = None, atomic: bool = True):
        self.path = Path(path)
        if self.path.exists():
            raise UserError(f"{self.path}: already exists; refusing to overwrite")
        self._tmp = None
        work = self.path
        if self.path.parent.exists() and not self.path.parent.is_dir():
            raise UserError(f"{self.path}: cannot create the bag ({self.path.parent} is not a "
                            f"directory)")
        try:
            if atomic:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self._tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.partial-",
                                                  dir=self.path.parent))
                work = self._tmp / self.path.name     # the MCAP is named after its directory
            self._w = Writer(work, version=9, storage_plugin=StoragePlugin.MCAP)
            self._w.STORAGE_PLUGINS = {StoragePlugin.MCAP: chunks.OrderedStorage}
            for k, v in (custom or {}).items():
                self._w.set_custom_data(k, str(v))
            self._conns = {}
            self._w.open()
        except OSError as e:
            self._remove_tmp()
            raise self._disk_error(e, "cannot create the bag") from None

    @property
    def out_of_order(self) -> int:
        """Messages that reached the disk after a later one (0 unless a topic went back)."""
        return self._w.storage.out_of_order if self._w.storage else self._out_of_order

    def _disk_error(self, e, what):
        return UserError(f"{self.path}: {what} ({e.strerror or e})")

    def _remove_tmp(self):
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def set_custom_data(self, key, value):
        self._w.set_custom_data(key, str(value))

    def add_topic(self, topic, msgtype, qos=QOS_RELIABLE, msgdef=None, rihs01=None):
        if topic not in self._conns:
            with _c_yaml():
                self._conns[topic] = self._w.add_connection(
                    topic, msgtype, typestore=TYPESTORE, msgdef=msgdef, rihs01=rihs01,
                    offered_qos_profiles=[qos])
        return self._conns[topic]

    def _release(self):
        """Held messages to disk once a chunk's worth is safely in order."""
        storage = self._w.storage
        if storage.held_bytes >= chunks.CHUNK_BYTES:
            try:
                storage.release(storage.watermark())
            except OSError as e:
                raise self._disk_error(e, "write failed") from None

    def flush(self, fsync: bool = False):
        """Put every message written so far on disk (in order: the caller writes nothing
        earlier afterwards), as whole MCAP chunks."""
        storage = self._w.storage
        try:
            storage.flush_all()
            storage.bio.flush()
            if fsync:
                os.fsync(storage.bio.fileno())
        except OSError as e:
            raise self._disk_error(e, "write failed") from None

    def _info(self) -> dict:
        """metadata.yaml's content for what has been written (rosbag2 version 9)."""
        w = self._w
        count = sum(w.counts.values())
        start = w.min_timestamp if count else 0
        duration = max(0, w.max_timestamp - w.min_timestamp) if count else 0
        name = w.storage.path.name
        return {
            "version": w.version, "storage_identifier": "mcap", "relative_file_paths": [name],
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start}, "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {
                    "name": c.topic, "type": c.msgtype,
                    "serialization_format": c.ext.serialization_format,
                    "offered_qos_profiles": dump_qos_v9(c.ext.offered_qos_profiles),
                    "type_description_hash": c.digest},
                 "message_count": w.counts[c.id]} for c in w.connections],
            "compression_format": "", "compression_mode": "",
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": dict(w.custom_data) or None, "ros_distro": "jazzy"}

    def write_metadata(self):
        """Write metadata.yaml for what is written so far (atomically: temp + rename), in the
        layout rosbag2 writes at close. PyYAML's C emitter: rosbags' own (ruamel) took 260 ms
        here, half a recorder's time at two refreshes a second."""
        tmp = self._w.metapath.with_suffix(".yaml.tmp")
        try:
            tmp.write_text(yaml.dump({"rosbag2_bagfile_information": self._info()},
                                     Dumper=_C_DUMPER, default_flow_style=False))
            tmp.replace(self._w.metapath)
        except OSError as e:
            raise self._disk_error(e, "cannot write metadata.yaml") from None

    def write(self, topic, msgtype, log_ns: int, msg):
        conn = self.add_topic(topic, msgtype)
        data = msg if isinstance(msg, (bytes, bytearray, memoryview)) else \
            TYPESTORE.serialize_cdr(msg, msgtype)
        self._w.write(conn, int(log_ns), data)
        self._release()

    def write_arrays(self, blocks, whole: bool = False):
        """Many messages at once: ``blocks`` [(topic, msgtype, log ns array, data)], data N×L
        uint8 (one CDR message a row, see bagio.cdr; ``whole``: whole MCAP message records,
        bagio.chunks) or a list of bytes."""
        storage, w = self._w.storage, self._w
        for topic, mt, log, data in blocks:
            conn = self.add_topic(topic, mt)
            log = np.asarray(log, np.int64)
            if not len(log):
                continue
            if isinstance(data, np.ndarray):
                recs = data if whole else chunks.records(conn.id, log, data)
                storage.add_records(conn.id, log, recs)
                w.counts[conn.id] += len(log)
                w.min_timestamp = min(w.min_timestamp, int(log.min()))
                w.max_timestamp = max(w.max_timestamp, int(log.max()))
            else:
                for n, r in zip(log.tolist(), data):
                    w.write(conn, int(n), bytes(r))
        self._release()

    def close(self):
        w = self._w
        try:
            info = self._info()
            with _c_yaml():
                text = yaml.dump(info, Dumper=_C_DUMPER, default_flow_style=False,
                                 sort_keys=False).strip()
            self._out_of_order = w.storage.out_of_order
            w.storage.close(w.version, text)
            w.storage = None
            tmp = w.metapath.with_suffix(".yaml.tmp")
            tmp.write_text(yaml.dump({"rosbag2_bagfile_information": info}, Dumper=_C_DUMPER,
                                     default_flow_style=False, sort_keys=False))
            tmp.replace(w.metapath)
            if self._tmp is not None:
                if self.path.exists():
                    raise UserError(f"{self.path}: appeared while writing; refusing to overwrite"
                                    f" (the new bag is in {self._tmp})")
                w.path.rename(self.path)
                self._tmp.rmdir()
        except OSError as e:
            self.abort()
            raise self._disk_error(e, "write failed") from None

    def abort(self):
        """Stop writing; an atomic bag is removed, a recording is left for reindex."""
        with contextlib.suppress(Exception):
            self._w.abort()
        self._remove_tmp()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        if exc_type is None:
            self.close()
        else:
            self.abort()


def samples_like(msg, msgtype: str, n: int) -> np.ndarray:
    """``n`` copies of ``msg`` as structured CDR samples (bagio.cdr) to fill and encode: its
    constant parts (frame, names, covariance conventions) come from the message builders."""
    data = np.frombuffer(bytes(TYPESTORE.serialize_cdr(msg, msgtype)), np.uint8)
    lay = cdr.layout_of(msgtype, data)
    return cdr.repeat(lay.decode(data.reshape(1, -1)), n)


def write_sensor_bag(path, imus: dict, points: dict | None = None, custom: dict | None = None,
                     lin_var=None, ang_var=None):
    """Write IMU and point topics from arrays (the synthetic bags, import and tests use this).

    ``imus``: topic -> (t s, lin N×3 m/s², ang N×3 rad/s or None, frame[, quat N×4 xyzw]);
    an IMU with ``quat`` has its orientation marked known (covariance 0), else not provided;
    ``points``: topic -> (t s, xyz N×3 m, frame). Log time = header stamp, plus
    ``LOG_EPOCH_NS`` for relative stamps (custom_data ``log_time_offset_ns`` says so). An IMU
    without ``ang`` says so (angular_velocity_covariance[0] = −1, REP-145: not provided).
    """
    stamps = [np.asarray(v[0], float) for v in list(imus.values()) + list((points or {}).values())]
    offset = log_offset_for(np.concatenate(stamps) if stamps else [])
    custom = dict(custom or {})
    if offset:
        custom["log_time_offset_ns"] = str(offset)
    with BagWriter(path, custom) as w:
        for topic, (t, lin, ang, frame, *quat) in imus.items():
            av = None if ang is None else ang_var
            ang = np.zeros_like(lin) if ang is None else ang
            known = bool(quat) and quat[0] is not None
            q = np.asarray(quat[0]) if known else np.tile([0.0, 0.0, 0.0, 1.0], (len(lin), 1))
            for tk, lk, ak, qk in zip(np.asarray(t).tolist(), np.asarray(lin).tolist(),
                                      np.asarray(ang).tolist(), q.tolist()):
                w.write(topic, "sensor_msgs/msg/Imu", int(round(tk * 1e9)) + offset,
                        imu_msg(tk, frame, lk, ak, qk, lin_var=lin_var, ang_var=av,
                                orientation_known=known))
        for topic, (t, xyz, frame) in (points or {}).items():
            for tk, pk in zip(np.asarray(t).tolist(), np.asarray(xyz).tolist()):
                w.write(topic, "geometry_msgs/msg/PointStamped", int(round(tk * 1e9)) + offset,
                        point_msg(tk, frame, pk))
