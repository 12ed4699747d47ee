"""The moving figure (model/figure.py) and predicted/body (messages.py) against the model's
own kinematics, worked out here from the thesis chain (not from figure.py), on a ``simulate``
output of the L7 bag — a RECONSTRUCTION from published peak values, not the original
recording; plus the decimation rule, the registration of the measured targets, the helmet's
combined CG by the parallel-axis rule, and the hand-written CDR against rosbags and rclpy."""

import math
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros import config
from atb_neck_ros.bagio import TYPESTORE
from atb_neck_ros.messages import BODY_TOPIC, BODY_TYPE, body_cdr, body_markers
from atb_neck_ros.model import build, figure
from atb_neck_ros.model.segments import IMU_TO_MASK_TARGET
from atb_neck_ros.model.simulator import simulate
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]
L7_BAG = ROOT / "bags" / "l7_drop_10g"          # reconstruction from published peaks
FITTED = ROOT / "config" / "l7_fitted.yaml"


def rot(phi, v):
    """R(φ)·(x, z), rotation about +y (the chain's convention, written out again here)."""
    return np.array([v[0] * math.cos(phi) + v[1] * math.sin(phi),
                     -v[0] * math.sin(phi) + v[1] * math.cos(phi)])


def kinematics(seg, s, th1, th2, torso_dz):
    """Thesis chain: p1 = (0, −s) on the torso, OC = p1 + R(θ1) r12, head CG = OC +
    R(θ1+θ2) r_H, head IMU point = OC + R(θ1+θ2) r_IMU (frame seat, T1 at rest = origin)."""
    p1 = np.array([0.0, torso_dz - s])
    oc = p1 + rot(th1, seg.c7t1_to_oc)
    return {"oc": oc, "head_cg": oc + rot(th1 + th2, seg.oc_to_head_cg),
            "head_imu": oc + rot(th1 + th2, seg.oc_to_head_imu),
            "mask": oc + rot(th1 + th2, seg.oc_to_head_imu)
            + rot(th1 + th2, IMU_TO_MASK_TARGET)}


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    out = tmp_path_factory.mktemp("body") / "sim"
    p = cli("simulate", L7_BAG, "--config", FITTED, "-o", out)
    assert p.returncode == 0, p.stderr
    from rosbags.rosbag2 import Reader
    msgs = {}
    with Reader(out) as reader:
        for conn, log_ns, data in reader.messages():
            if conn.topic in (BODY_TOPIC, "/predicted/neck/joint_states", "/seat/imu"):
                assert conn.topic != BODY_TOPIC or conn.msgtype == BODY_TYPE
                msgs.setdefault(conn.topic, []).append(
                    TYPESTORE.deserialize_cdr(data, conn.msgtype))
    return msgs


def _stamp_ns(m):
    if hasattr(m, "markers"):                     # a MarkerArray: every marker's stamp
        (ns,) = {_stamp_ns(k) for k in m.markers}
        return ns
    return m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec


def _marker(ma, ns):
    (m,) = [k for k in ma.markers if k.ns == ns]
    return m


@pytest.mark.readme("atb-neck simulate")
def test_head_marker_is_the_models_head_cg_at_every_published_stamp(simulated):
    cfg = config.load(FITTED)
    model = build(cfg.spec)
    drive = simulated["/seat/imu"]
    t = np.array([_stamp_ns(m) for m in drive]) * 1e-9
    f = np.array([[m.linear_acceleration.x, m.linear_acceleration.y,
                   m.linear_acceleration.z] for m in drive])
    res = simulate(model, t, f)
    by_ns = {int(round(tk * 1e9)): k for k, tk in enumerate(res.t)}
    joints = {_stamp_ns(m): m.position for m in simulated["/predicted/neck/joint_states"]}
    body = simulated[BODY_TOPIC]
    assert len(body) >= 40
    seg = model.segments
    worst = 0.0
    for ma in body:
        ns = _stamp_ns(ma)
        assert ns in joints and ns in by_ns            # a drive sample's stamp
        k = by_ns[ns]
        s, th1, th2 = joints[ns]
        want = kinematics(seg, s, th1, th2, res.torso_dz[k])
        assert all(m.header.frame_id == "seat" for m in ma.markers)
        for ns_, point in (("predicted/head_cg", "head_cg"), ("predicted/head", "head_imu"),
                           ("predicted/oc", "oc"), ("predicted/mask", "mask")):
            p = _marker(ma, ns_).pose.position
            err = max(abs(p.x - want[point][0]), abs(p.z - want[point][1]), abs(p.y))
            worst = max(worst, err)
        # and the simulator's own output: head IMU point displacement relative to the torso
        p = _marker(ma, "predicted/head").pose.position
        rest = np.add(seg.c7t1_to_oc, seg.oc_to_head_imu)
        assert p.x == pytest.approx(rest[0] + res.head_dx[k], abs=1e-9)
        assert p.z == pytest.approx(rest[1] + res.head_dz[k] + res.torso_dz[k], abs=1e-9)
    assert worst < 1e-9
    # the head moves in the impact (the check is not on a figure standing still)
    z = [_marker(ma, "predicted/head_cg").pose.position.z for ma in body]
    assert max(z) - min(z) > 0.01


def test_decimation_rate_is_the_configs(simulated):
    cfg = config.load(FITTED)
    stamps = np.array([_stamp_ns(m) for m in simulated[BODY_TOPIC]])
    drive = np.array([_stamp_ns(m) for m in simulated["/seat/imu"]])
    assert cfg.markers_rate == 50.0
    period = np.diff(stamps) * 1e-9
    assert np.allclose(period, 1.0 / cfg.markers_rate, atol=1e-6)          # 20 ms
    assert stamps[0] == drive[0]
    assert len(stamps) == math.ceil(len(drive) / 20) == 45 and len(drive) == 895  # 1 kHz
    assert list(stamps) == list(drive[figure.decimate(drive, 50.0)])


def test_measured_targets_and_path_are_drawn(simulated):
    """The L7 bag has /head/position and /chest/position: drawn in the measured colour,
    registered so the mask target starts on the model's, then moving as measured."""
    body = simulated[BODY_TOPIC]
    first, last = body[0], body[-1]
    pm, mm = _marker(first, "predicted/mask").pose.position, _marker(
        first, "measured/mask").pose.position
    assert (pm.x, pm.z) == pytest.approx((mm.x, mm.z), abs=1e-6)
    assert _marker(first, "measured/mask").color.b > _marker(first, "predicted/mask").color.b
    assert "measured (/chest/position, /head/position)" == _marker(first, "measured/label").text
    z = [_marker(ma, "measured/mask").pose.position.z for ma in body]
    assert max(z) - min(z) > 0.02                 # the mask moved ≈ 1.6 in in the test
    path = _marker(last, "predicted/head_cg_path")
    assert path.type == 4 and 40 <= len(path.points) <= 51   # last second at 50 Hz


def test_no_position_topics_says_so():
    model = build(config.load(FITTED).spec)
    row = figure.LiveFigure(model, 50.0)
    from atb_neck_ros.model.simulator import Simulator
    r = Simulator(model).step(0.0, 0.0, 0.0, 9.80665)
    prims = row.frame(0, r)
    names = {p.name for p in prims}
    assert "measured/mask" not in names and "measured/chest" not in names
    (note,) = [p for p in prims if p.name == "measured/label"]
    assert note.text.startswith("no measured positions")


def test_decimator_rule():
    d = figure.Decimator(50.0)
    ns = [k * 1_000_000 for k in range(100)]
    assert [k for k in range(100) if d.due(ns[k])] == list(range(0, 100, 20))
    # jittered stamps 0.01 % short of the period still count; a stamp going back restarts
    d = figure.Decimator(50.0)
    assert d.due(0) and d.due(19_999_000) and not d.due(20_000_000) and d.due(5)
    assert not figure.Decimator(0.0).due(0)


def test_helmet_mass_moves_the_head_cg_by_the_parallel_axis_rule():
    spec = config.load(FITTED).spec.with_effect("helmet_mass", {"dm": 1.2, "dx": 0.05,
                                                                "dz": 0.08})
    model = build(spec)
    t = np.arange(0.0, 0.3, 1e-3)
    f = np.c_[np.zeros_like(t), np.zeros_like(t), np.where(t > 0.1, 9.80665 * 8, 9.80665)]
    res = simulate(model, t, f)
    pts = figure.model_points(model, res.data)
    m_head = config.load(FITTED).spec.segments.head_mass
    cg = (m_head * np.array(pts["head_imu"]) + 1.2 * np.array(pts["helmet"])) / (m_head + 1.2)
    assert np.max(np.abs(cg - np.array(pts["head_cg"]))) < 1e-12
    # the helmet point is (dx, dz) in the head frame from the head's own CG
    phi = res.head_pitch
    d = np.array(pts["helmet"]) - np.array(pts["head_imu"])
    assert np.allclose(d[0], 0.05 * np.cos(phi) + 0.08 * np.sin(phi), atol=1e-12)
    assert np.abs(phi).max() > 1e-3                                  # it did pitch
    names = {p.name for p in figure.primitives(figure.model_points(model, res.data[-1]))}
    assert "predicted/helmet_mass" in names


def test_cdr_is_rosbags_and_rclpy_bytes():
    from rclpy.serialization import deserialize_message, serialize_message
    from visualization_msgs.msg import MarkerArray
    model = build(config.load(FITTED).spec.with_effect("helmet_mass", {"dm": 1.0, "dx": 0.02,
                                                                       "dz": 0.03}))
    from atb_neck_ros.model.simulator import Simulator
    row = Simulator(model).step(0.0, 1.0, 0.0, 9.80665)
    pts = figure.model_points(model, row)
    path = [(0.07 + 1e-4 * k, 0.15 - 1e-4 * k) for k in range(51)]
    for measured, trail in ((None, path[:3]), ({"mask": (0.2, 0.19), "chest": (0.22, -0.1)},
                                                path), ({"mask": (0.2, 0.19)}, [])):
        prims = figure.primitives(pts, trail, measured)
        mine = body_cdr(1_234_567_891_011, prims)
        assert mine == bytes(TYPESTORE.serialize_cdr(body_markers(1_234_567_891_011, prims),
                                                     BODY_TYPE))
        m = deserialize_message(mine, MarkerArray)
        assert len(m.markers) == len(prims)
        assert m.markers[0].header.stamp.sec == 1234 and m.markers[0].header.frame_id == "seat"
        again = deserialize_message(serialize_message(m), MarkerArray)
        assert [k.ns for k in again.markers] == [p.name for p in prims]
