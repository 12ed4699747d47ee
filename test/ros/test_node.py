"""The real head_neck_node process, bags played in over DDS, outputs collected here."""

import math
import time

import numpy as np
import pytest

from test.ros.harness import (ROOT, Collector, Procs,  # sets the isolated domain first
                              previous_passes, set_parameter)

rclpy = pytest.importorskip("rclpy")
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from atb_neck_ros import bagio, config  # noqa: E402
from atb_neck_ros.analysis.evaluation.runs import run  # noqa: E402

BAG = ROOT / "bags" / "l7_drop_10g"
CFG = ROOT / "config" / "l7_slip.yaml"
PRED = {"/predicted/head/imu": Imu, "/predicted/neck/joint_states": JointState,
        "/predicted/neck/load": WrenchStamped, "/predicted/injury/margin": WrenchStamped}


@pytest.fixture
def ros():
    rclpy.init()
    node = rclpy.create_node("atb_neck_test_subscriber")
    procs = Procs()
    yield node, procs
    procs.stop_all()
    node.destroy_node()
    rclpy.try_shutdown()


def _stamp(m):
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


def test_one_output_per_drive_sample_equal_to_simulate(ros):
    node, procs = ros
    col = Collector(node, PRED)
    nd = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", CFG)
    assert col.spin_until(lambda: node.count_publishers("/predicted/head/imu") > 0, 15)
    procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--topics", "/chest/imu", "--delay", "0.5")
    drive = bagio.read_bag(BAG).get("/chest/imu")
    n = len(drive)
    assert col.spin_until(lambda: all(len(v) >= n for v in col.msgs.values()), 40)
    col.spin_until(lambda: False, 0.5)                      # nothing extra arrives
    for topic, msgs in col.msgs.items():
        assert len(msgs) == n, topic
        assert np.array_equal(np.array([_stamp(m) for m in msgs]), drive.t), topic
    expected = run(config.load(CFG), BAG).result
    got = np.array([m.linear_acceleration.z for m in col.msgs["/predicted/head/imu"]])
    assert np.max(np.abs(got - expected.head_fz)) < 1e-9
    assert procs.sigint(nd, 2.0) == 0, procs.tail(nd)


def test_bad_config_one_line_nonzero(ros, tmp_path):
    _, procs = ros
    bad = tmp_path / "bad.yaml"
    bad.write_text("atb_neck:\n  ros__parameters:\n    effects:\n"
                   "      slip_joint: {enabled: true, k1: -1.0, c1: 1.0}\n")
    p = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", bad)
    out, _ = p.communicate(timeout=20)
    assert p.returncode != 0
    lines = [ln for ln in out.strip().splitlines() if ln]
    assert len(lines) == 1 and "effects.slip_joint.k1" in lines[0]


def test_fuzzed_drive_never_crashes_or_publishes_nonfinite(ros):
    node, procs = ros
    col = Collector(node, {"/predicted/head/imu": Imu, "/predicted/neck/load": WrenchStamped,
                           "/diagnostics": DiagnosticArray})
    nd = procs.start("-m", "atb_neck_ros.ros.node")
    pub = node.create_publisher(Imu, "/seat/imu", 1000)
    assert col.spin_until(lambda: pub.get_subscription_count() > 0, 15)
    rng = np.random.default_rng(3)
    sent = 0

    def send(t, xyz, frame="seat"):
        nonlocal sent
        m = Imu()
        m.header.frame_id = frame
        m.header.stamp.sec, m.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9)) % 10**9
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = xyz
        pub.publish(m)
        sent += 1
        if sent % 10 == 0:
            time.sleep(0.01)      # pace: robustness here, not throughput (benchmarks)

    t = 1.0
    for k in range(600):
        t += 1e-3
        kind = k % 12
        if kind == 1:
            send(t, (math.nan, 0.0, 9.8))
        elif kind == 2:
            send(t, (0.0, math.inf, 9.8))
        elif kind == 3:
            send(t - 1e-3, (0.0, 0.0, 9.8))                  # duplicated stamp
        elif kind == 4:
            send(t - 0.5, (0.0, 0.0, 9.8), frame="")         # backwards, empty frame
        elif kind == 5:
            send(t, (1e12, -1e12, 1e12))                     # huge
        else:
            send(t, tuple(rng.normal(0, 30, 3)))
        if k % 50 == 0:
            for _ in range(200):                             # a burst
                t += 1e-4
                send(t, (0.0, 0.0, 9.8 + rng.normal(0, 100)))
    col.spin_until(lambda: False, 3.0)
    assert nd.poll() is None, "node crashed"
    vals = [v for m in col.msgs["/predicted/head/imu"]
            for v in (m.linear_acceleration.x, m.linear_acceleration.z, m.angular_velocity.y)]
    vals += [v for m in col.msgs["/predicted/neck/load"] for v in (m.wrench.force.z,
                                                                    m.wrench.torque.y)]
    assert vals and all(math.isfinite(v) for v in vals)
    diag = {kv.key: kv.value for kv in col.msgs["/diagnostics"][-1].status[0].values}
    # 4 of every 12 paced samples are NaN/Inf/duplicate/huge: 200 sent; allow for a few lost
    assert int(diag["samples_rejected"]) >= 100
    assert int(diag["samples_received"]) <= sent
    assert procs.sigint(nd, 2.0) == 0, procs.tail(nd)


def test_live_parameter_change_refused_and_accepted(ros):
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import SetParameters
    node, procs = ros
    nd = procs.start("-m", "atb_neck_ros.ros.node")
    cli = node.create_client(SetParameters, "/atb_neck/set_parameters")

    def set_(name, value):
        return set_parameter(node, cli, name, ParameterType.PARAMETER_DOUBLE, double_value=value)

    bad = set_("effects.slip_joint.k1", -5.0)
    assert not bad.successful and "effects.slip_joint.k1" in bad.reason
    assert set_("effects.slip_joint.k1", 9000.0).successful
    assert procs.sigint(nd, 2.0) == 0, procs.tail(nd)


@pytest.mark.readme("atb-neck replay")
def test_replay_end_to_end(tmp_path):
    import subprocess
    import sys
    out = tmp_path / "rec"
    p = subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", "replay", BAG, "--config", CFG,
                        "-o", out], cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr[-2000:]
    rec = bagio.read_bag(out)
    n = len(bagio.read_bag(BAG).get("/chest/imu"))
    for topic in PRED:
        assert len(rec.get(topic)) == n
    body = bagio.read_bag(out, keep_raw=True).raw.get("/predicted/body", [])
    assert len(body) == -(-n // 20)        # the moving figure at 50 Hz: replays in 3D
    assert "reconstructed from published peak values" in p.stdout


def test_watch_the_error_fall_live(ros, tmp_path):
    """L7 looped into the node running config/l7_fitted.yaml without its last ladder step
    (slip_quadratic_damping disabled); enabling it by SetParameters lowers the head-z RMS of a
    full pass on /diagnostics; an invalid value is refused."""
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import SetParameters
    node, procs = ros
    cfg = config.load(ROOT / "config" / "l7_fitted.yaml")
    c2 = cfg.spec.effects["slip_quadratic_damping"]
    minus = cfg.with_spec(cfg.spec.without_effect("slip_quadratic_damping"))
    minus = minus.__class__(**{**minus.__dict__, "disabled": {"slip_quadratic_damping": c2}})
    path = tmp_path / "minus_c2.yaml"
    config.dump(minus, path)
    col = Collector(node, {"/diagnostics": DiagnosticArray})
    nd = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", path)
    cli = node.create_client(SetParameters, "/atb_neck/set_parameters")
    assert cli.wait_for_service(timeout_sec=15)
    procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--loop", "--topics", "/seat/imu",
                "/head/imu")

    def passes():
        return previous_passes(col)
    assert col.spin_until(lambda: len(passes()) >= 1, 30)
    before = passes()[-1]
    assert "slip_quadratic_damping" not in before[1]

    def set_(name, ptype, **value):
        return set_parameter(node, cli, name, ptype, **value)
    refused = set_("effects.slip_quadratic_damping.c2", ParameterType.PARAMETER_DOUBLE,
                   double_value=-1.0)
    assert not refused.successful and "c2" in refused.reason
    assert set_("effects.slip_quadratic_damping.enabled", ParameterType.PARAMETER_BOOL,
                bool_value=True).successful
    assert col.spin_until(lambda: any("slip_quadratic_damping" in p[1] for p in passes()), 30)
    after = [p for p in passes() if "slip_quadratic_damping" in p[1]][-1]
    assert after[0] < 0.5 * before[0], (before, after)
    assert procs.sigint(nd, 2.0) == 0, procs.tail(nd)
