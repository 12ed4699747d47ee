"""predicted/body from the live node on real DDS (loopback, an isolated domain): the L7 bag —
a RECONSTRUCTION from published peak values, not the original recording — played into
head_neck_node; every figure carries a drive sample's stamp, at the markers.rate decimation,
draws the bag's measured targets, equals what ``simulate`` writes for the same sample, and
markers.rate 0 turns it off."""

import numpy as np
import pytest

from atb_neck_ros.testing import L7_BAG as BAG, L7_FITTED as CFG   # the plugin's fixtures

rclpy = pytest.importorskip("rclpy")
from sensor_msgs.msg import Imu  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from atb_neck_ros import config  # noqa: E402
from atb_neck_ros.analysis.evaluation.runs import run  # noqa: E402
from atb_neck_ros.model import build, figure  # noqa: E402


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _play(head_neck_node, play_bag, collect_topics, *ros_args):
    """The node (SIGINT after the test, exit code 0 asserted by the plugin), the whole L7 bag
    played into it; the collector of its head IMU and figure topics, drive samples played."""
    col = collect_topics({"/predicted/head/imu": Imu, "/predicted/body": MarkerArray})
    head_neck_node(CFG, *ros_args)
    played = play_bag(BAG)          # the topics the node reads, seen on the graph when it is up
    assert {"/seat/imu", "/head/position", "/chest/position"} <= set(played), played
    n = played["/seat/imu"]
    col.wait_for("/predicted/head/imu", n, 60)
    col.spin_until(lambda: False, 0.5)          # the last figure's messages in flight
    return col, n


def test_node_publishes_the_figure_on_drive_stamps(head_neck_node, play_bag, collect_topics):
    col, n = _play(head_neck_node, play_bag, collect_topics)
    drive = [_ns(m.header.stamp) for m in col.msgs["/predicted/head/imu"]]
    body = col.msgs["/predicted/body"]
    stamps = [{_ns(k.header.stamp) for k in ma.markers} for ma in body]
    assert all(len(s) == 1 for s in stamps)
    stamps = [s.pop() for s in stamps]
    assert set(stamps) <= set(drive)                            # drive samples' stamps
    assert stamps == [drive[k] for k in figure.decimate(drive, 50.0)]   # 50 Hz of 1 kHz
    assert len(stamps) == -(-n // 20)
    # the measured targets arrived (L7 has /head/position, /chest/position) and are drawn
    late = body[len(body) // 2]
    assert {"measured/mask", "measured/chest"} <= {k.ns for k in late.markers}
    # the head CG marker is the offline model's at the same stamp (the same code, to 1e-9 m)
    r = run(config.load(CFG), BAG)
    k = {int(round(t * 1e9)): i for i, t in enumerate(r.result.t)}
    model = build(r.cfg.spec)
    for ma, ns in zip(body, stamps):
        p = [m for m in ma.markers if m.ns == "predicted/head_cg"][0].pose.position
        want = figure.model_points(model, r.result.data[k[ns]])["head_cg"]
        assert abs(p.x - want[0]) < 1e-9 and abs(p.z - want[1]) < 1e-9


@pytest.mark.readme("head_neck_node")
def test_markers_rate_zero_publishes_no_figure(head_neck_node, play_bag, collect_topics):
    col, n = _play(head_neck_node, play_bag, collect_topics, "-p", "markers.rate:=0.0")
    assert len(col.msgs["/predicted/head/imu"]) == n and not col.msgs["/predicted/body"]
