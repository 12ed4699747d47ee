"""What the predicted topics carry, as plain numbers (docs/design.md §6); one mapping for bag and node.

The bag writer (rosbags types) and the node (rclpy types) both fill their messages from
:func:`predicted_fields`, so a recorded ``atb-neck simulate`` bag and the live topics agree.
"""

from itertools import chain
from struct import Struct

import numpy as np

from .model.chain import pitch_quaternion
from .model.effects.base import COORDINATE_NAMES
from .model.simulator import FIELD
from .topics import CHEST_IMU, CHEST_POSITION, HEAD_IMU, HEAD_POSITION, SEAT_IMU

PREDICTED_TOPICS = {
    "/predicted/head/imu": "sensor_msgs/msg/Imu",
    "/predicted/neck/joint_states": "sensor_msgs/msg/JointState",
    "/predicted/neck/load": "geometry_msgs/msg/WrenchStamped",
    "/predicted/injury/margin": "geometry_msgs/msg/WrenchStamped",
}
INPUT_TOPICS = {
    SEAT_IMU: "sensor_msgs/msg/Imu",
    CHEST_IMU: "sensor_msgs/msg/Imu",
    HEAD_IMU: "sensor_msgs/msg/Imu",
    HEAD_POSITION: "geometry_msgs/msg/PointStamped",
    CHEST_POSITION: "geometry_msgs/msg/PointStamped",
}
_F = FIELD


def predicted_fields(row, margin=(0.0, 0.0, 0.0, 0.0, 0.0)):
    """Field values of the four predicted messages for one model output row.

    ``margin`` = (axial N, shear N, moment N·m, 1 − Nij, DRI limit − DRI) from the injury
    module; the margin wrench is force = (shear, 0, axial), torque = (1 − Nij, moment, DRI).
    Returns a dict topic -> tuple of values, in the layout the message fillers expect:
    imu: (linear_acceleration xyz, angular_velocity xyz, orientation xyzw);
    joint_states: (names, positions, velocities, efforts); wrenches: (force xyz, torque xyz).
    ``row`` may also be the columns of many rows (``data.T``, with ``margin`` likewise): the
    values are then arrays (constants stay scalars), as the bag writer uses it.
    """
    imu = ((row[_F["head_fx"]], 0.0, row[_F["head_fz"]]),
           (0.0, row[_F["head_rate"]], 0.0),
           pitch_quaternion(row[_F["head_pitch"]]))       # φ about +y, head rel. seat
    joints = (COORDINATE_NAMES,
              (row[_F["slip"]], row[_F["theta1"]], row[_F["theta2"]]),
              (row[_F["slip_rate"]], row[_F["theta1_rate"]], row[_F["theta2_rate"]]),
              (row[_F["slip_force"]], row[_F["torque1"]], row[_F["torque2"]]))
    load = ((row[_F["neck_fx"]], 0.0, row[_F["neck_fz"]]), (0.0, row[_F["neck_my"]], 0.0))
    axial, shear, moment, nij_margin, dri_margin = margin
    marg = ((shear, 0.0, axial), (nij_margin, moment, dri_margin))
    return {"/predicted/head/imu": imu, "/predicted/neck/joint_states": joints,
            "/predicted/neck/load": load, "/predicted/injury/margin": marg}


# The moving figure (model/figure.py) as visualization_msgs/MarkerArray: a few figures a
# second, not one per drive sample, so it is not among PREDICTED_TOPICS.
BODY_TOPIC = "/predicted/body"
BODY_TYPE = "visualization_msgs/msg/MarkerArray"
_MARKER_KIND = {"sphere": 2, "line": 4, "text": 9}      # SPHERE, LINE_STRIP, TEXT_VIEW_FACING


def body_markers(stamp_ns: int, prims, frame: str = "seat"):
    """The MarkerArray (rosbags message) of figure primitives at a drive sample's stamp: one
    marker per primitive, namespace = its name, id 0 (each figure replaces the last);
    spheres at ``pose.position``, lines as LINE_STRIP ``points``, text facing the viewer."""
    from .bagio import TYPESTORE
    T = TYPESTORE.types
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    header = T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](sec, nsec), frame)
    point, zero = T["geometry_msgs/msg/Point"], np.zeros(0, np.uint8)
    markers = []
    for p in prims:
        at = p.points[0] if p.kind != "line" else (0.0, 0.0, 0.0)
        size = (p.size,) * 3 if p.kind == "sphere" else (p.size, 0.0, 0.0) \
            if p.kind == "line" else (0.0, 0.0, p.size)
        markers.append(T["visualization_msgs/msg/Marker"](
            header=header, ns=p.name, id=0, type=_MARKER_KIND[p.kind], action=0,
            pose=T["geometry_msgs/msg/Pose"](point(*at),
                                             T["geometry_msgs/msg/Quaternion"](0, 0, 0, 1)),
            scale=T["geometry_msgs/msg/Vector3"](*size),
            color=T["std_msgs/msg/ColorRGBA"](*p.color),
            lifetime=T["builtin_interfaces/msg/Duration"](0, 0), frame_locked=False,
            points=[point(*q) for q in p.points] if p.kind == "line" else [],
            colors=[], texture_resource="",
            texture=T["sensor_msgs/msg/CompressedImage"](      # unused: empty, unstamped
                T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](0, 0), ""), "", zero),
            uv_coordinates=[], text=p.text, mesh_resource="",
            mesh_file=T["visualization_msgs/msg/MeshFile"]("", zero),
            mesh_use_embedded_materials=False))
    return T[BODY_TYPE](markers)


def body_cdr(stamp_ns: int, prims, frame: str = "seat") -> bytes:
    """:func:`body_markers` as CDR bytes (what the node publishes and ``simulate`` writes).

    Each marker's bytes are a template per (alignment, frame, primitive's constant parts)
    with the stamp, the position and the points packed into it: rosbags' serialiser took
    ≈ 0.28 ms a figure here, this ≈ 0.04 ms (the node's data path pays it, 50 times a
    second); test/model/test_figure.py checks the bytes against rosbags' and rclpy's."""
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    out = bytearray(b"\x00\x01\x00\x00")
    out += _U32.pack(len(prims))
    for p in prims:
        line = p.kind == "line"
        key = ((len(out) - 4) % 8, frame, p.name, p.kind, len(p.points) if line else 0,
               p.text, p.color, p.size)
        t = _TEMPLATES.get(key) or _template(key)
        base = len(out)
        out += t[0]
        _TIME.pack_into(out, base + t[1], sec, nsec)
        if line:
            t[4].pack_into(out, base + t[3], *chain.from_iterable(p.points))
        else:
            _D3.pack_into(out, base + t[2], *p.points[0])
    return bytes(out)


def body_cdr_many(stamps_ns, prims, frame: str = "seat") -> list:
    """:func:`body_cdr` of many figures of one layout at once, the same bytes: ``prims`` in
    :func:`~atb_neck_ros.model.figure.primitives`' array form (every coordinate an array
    over the figures, or a constant), ``stamps_ns`` their stamps. The figure's bytes are
    its markers' templates joined, copied once per figure, with the stamps and the
    coordinates written in as columns."""
    ns = np.asarray(stamps_ns, np.int64)
    n = len(ns)
    parts = [b"\x00\x01\x00\x00" + _U32.pack(len(prims))]
    size, stamps, values = len(parts[0]), [], []
    for p in prims:
        line = p.kind == "line"
        key = ((size - 4) % 8, frame, p.name, p.kind, len(p.points) if line else 0, p.text,
               p.color, p.size)
        t = _TEMPLATES.get(key) or _template(key)
        parts.append(t[0])
        stamps.append(size + t[1])
        values.append((size + (t[3] if line else t[2]), p.points if line else p.points[:1]))
        size += len(t[0])
    buf = np.tile(np.frombuffer(b"".join(parts), np.uint8), (n, 1))
    time = np.empty(n, [("sec", "<i4"), ("nsec", "<u4")])
    time["sec"], time["nsec"] = np.divmod(ns, 1_000_000_000)
    raw = time.view(np.uint8).reshape(n, 8)
    for at in stamps:
        buf[:, at:at + 8] = raw
    for at, points in values:
        cols = np.empty((n, 3 * len(points)), "<f8")
        for j, c in enumerate(chain.from_iterable(points)):
            cols[:, j] = c
        buf[:, at:at + cols.shape[1] * 8] = cols.view(np.uint8)
    return [row.tobytes() for row in buf]


_TEMPLATES = {}          # marker byte templates (few: one per part, path length, alignment)


def _template(key):
    """(bytes, stamp offset, position offset, points offset, points' Struct) of one marker,
    written field by field at the given alignment with a zero stamp, position and points."""
    align, frame, name, kind, n_points, text, color, size = key
    out = _CDR()
    out.buf.extend(b"\x00" * align)
    start = len(out.buf)
    out._align(4)
    at_stamp = len(out.buf) - start
    out.time(0, 0)
    out.string(frame)
    out.string(name)
    out.pack(_I3, 4, 0, _MARKER_KIND[kind], 0)                         # id, type, action ADD
    out._align(8)
    at_pos = len(out.buf) - start
    scale = (size,) * 3 if kind == "sphere" else (size, 0.0, 0.0) if kind == "line" else \
        (0.0, 0.0, size)
    out.pack(_D10, 8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, *scale)       # pose, scale
    out.pack(_F4, 4, *color)
    out.pack(_LIFE, 4, 0, 0, 0)                                        # lifetime, frame_locked
    out.u32(n_points)
    out._align(8)
    at_points = len(out.buf) - start
    out.buf.extend(b"\x00" * (24 * n_points))
    out.u32(0)                                                         # colors
    out.string("")                                                     # texture_resource
    out.time(0, 0)                                                     # texture (unused):
    out.string("")                                                     # header, format, data
    out.string("")
    out.u32(0)
    out.u32(0)                                                         # uv_coordinates
    out.string(text)
    out.string("")                                                     # mesh_resource
    out.string("")                                                     # mesh_file: filename,
    out.u32(0)                                                         # data
    out.buf.append(0)                                                  # embedded materials
    if len(_TEMPLATES) > 4096:
        _TEMPLATES.clear()
    t = _TEMPLATES[key] = (bytes(out.buf[start:]), at_stamp, at_pos, at_points,
                           Struct(f"<{3 * n_points}d"))
    return t


_I3, _D3, _D10, _F4 = Struct("<3i"), Struct("<3d"), Struct("<10d"), Struct("<4f")
_LIFE, _U32 = Struct("<iI?"), Struct("<I")


class _CDR:
    """CDR (XCDR1, little endian) written in order: each primitive aligned to its size,
    counted from the end of the 4-byte encapsulation header."""

    def __init__(self):
        self.buf = bytearray(b"\x00\x01\x00\x00")

    def _align(self, n):
        self.buf.extend(b"\x00" * ((-(len(self.buf) - 4)) % n))

    def pack(self, st, align, *values):
        self._align(align)
        self.buf.extend(st.pack(*values))

    def u32(self, v):
        self.pack(_U32, 4, v)

    def time(self, sec, nsec):
        self.pack(_TIME, 4, sec, nsec)

    def string(self, text):
        raw = text.encode()
        self.u32(len(raw) + 1)
        self.buf.extend(raw)
        self.buf.append(0)


_TIME = Struct("<iI")
