"""Segment properties as node parameters: a params file's segments.* (vectors [x, z]) drive
the node's model (its outputs equal `simulate` with the same config), and a bad value is
refused in one line at start-up and by SetParameters live."""

import numpy as np
import pytest

from test.ros.harness import ROOT, Collector, Procs, set_parameter  # isolated domain first

rclpy = pytest.importorskip("rclpy")
from sensor_msgs.msg import Imu  # noqa: E402

from atb_neck_ros import bagio, config  # noqa: E402
from atb_neck_ros.analysis.evaluation.runs import run  # noqa: E402
from atb_neck_ros.model.segments import Segments  # noqa: E402

BAG = ROOT / "bags" / "l7_drop_10g"
OTHER = Segments(neck_mass=1.3, neck_inertia=0.0025, head_mass=4.6, head_inertia=0.028,
                 c7t1_to_neck_cg=(0.012, 0.050), c7t1_to_oc=(0.030, 0.120),
                 oc_to_head_cg=(0.015, 0.045), oc_to_head_imu=(0.030, 0.040))


@pytest.fixture
def ros():
    rclpy.init()
    node = rclpy.create_node("atb_neck_segments_test")
    procs = Procs()
    yield node, procs
    procs.stop_all()
    node.destroy_node()
    rclpy.try_shutdown()


def test_node_runs_the_params_files_segments_and_refuses_bad_ones(ros, tmp_path):
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import SetParameters
    node, procs = ros
    path = tmp_path / "other.yaml"
    cfg = config.with_segments(config.load(ROOT / "config" / "l7_slip.yaml"), OTHER)
    config.dump(cfg, path)
    col = Collector(node, {"/predicted/head/imu": Imu})
    nd = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", path)
    cli = node.create_client(SetParameters, "/atb_neck/set_parameters")
    assert cli.wait_for_service(timeout_sec=15)
    assert col.spin_until(lambda: node.count_publishers("/predicted/head/imu") > 0, 15)
    procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--topics", "/chest/imu", "--delay", "0.5")
    n = len(bagio.read_bag(BAG).get("/chest/imu"))
    assert col.spin_until(lambda: len(col.msgs["/predicted/head/imu"]) >= n, 40)
    got = np.array([m.linear_acceleration.z for m in col.msgs["/predicted/head/imu"]])
    want = run(config.load(path), BAG).result.head_fz
    l7 = run(config.load(ROOT / "config" / "l7_slip.yaml"), BAG).result.head_fz
    assert np.max(np.abs(got - want)) < 1e-9
    assert np.max(np.abs(want - l7)) > 1.0                # the segments changed the answer
    bad = set_parameter(node, cli, "segments.head_mass", ParameterType.PARAMETER_DOUBLE,
                        double_value=50.0)
    assert not bad.successful and "segments.head_mass" in bad.reason and "kg" in bad.reason
    short = set_parameter(node, cli, "segments.c7t1_to_oc",
                          ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[0.03])
    assert not short.successful and "[x, z]" in short.reason
    ok = set_parameter(node, cli, "segments.c7t1_to_oc", ParameterType.PARAMETER_DOUBLE_ARRAY,
                       double_array_value=[0.031, 0.118])
    assert ok.successful, ok.reason
    assert procs.sigint(nd, 2.0) == 0, procs.tail(nd)


def test_bad_segment_in_params_file_is_one_line_and_nonzero(ros, tmp_path):
    _, procs = ros
    bad = tmp_path / "bad.yaml"
    bad.write_text("atb_neck:\n  ros__parameters:\n    segments:\n"
                   "      c7t1_to_oc: [0.045, 4.17]\n")
    p = procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", bad)
    out, _ = p.communicate(timeout=20)
    assert p.returncode != 0
    lines = [ln for ln in out.strip().splitlines() if ln]
    assert len(lines) == 1 and "segments.c7t1_to_oc" in lines[0] and "m" in lines[0], lines
