"""Every bag the project writes says ``ros_distro: jazzy`` in metadata.yaml, as rosbag2 on
Jazzy writes it: the synthesised bags (`atb-neck make-bags`, as the README writes it), the
output of `atb-neck simulate`, and a recording of `atb-neck record`."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import bagio
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]


def _distro(bag: Path) -> str:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return info["ros_distro"]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """`atb-neck make-bags` in an empty directory (its --root defaults to the current one)."""
    root = tmp_path_factory.mktemp("made")
    p = _cli("make-bags", cwd=root)
    assert p.returncode == 0, p.stderr[-2000:]
    return root


@pytest.mark.readme("atb-neck make-bags")
def test_make_bags_writes_jazzy_bags_equal_to_the_committed_ones(made):
    bags = [made / "bags" / "l7_drop_10g", *sorted((made / "test" / "data" / "hidden").glob(
        "hidden_*"))]
    assert len(bags) >= 8
    for bag in bags:
        assert _distro(bag) == "jazzy", bag
        committed = bagio.read_bag(ROOT / bag.relative_to(made))
        again = bagio.read_bag(bag)
        assert set(again.topics) == set(committed.topics)
        for topic, s in committed.series.items():                  # seeded: reproducible
            assert np.array_equal(again.series[topic].t, s.t), (bag, topic)


def test_simulate_output_is_jazzy(made, tmp_path):
    out = tmp_path / "sim"
    p = _cli("simulate", made / "bags" / "l7_drop_10g", "--config",
             ROOT / "config" / "l7_fitted.yaml", "-o", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    assert _distro(out) == "jazzy"


def test_recording_is_jazzy(ros_node, ros_procs, tmp_path):
    pytest.importorskip("rclpy")
    from atb_neck_ros.testing import Collector
    out = tmp_path / "rec"
    rec = ros_procs.start("-m", "atb_neck_ros.cli", "record", "-o", out, "--all")
    up = Collector(ros_node, {}).spin_until(          # its node is up: SIGINT now closes the bag
        lambda: rec.poll() is not None or "atb_neck_recorder" in ros_node.get_node_names(), 60)
    assert up and rec.poll() is None
    assert ros_procs.sigint(rec, 10.0) == 0, rec.stdout.read()
    assert _distro(out) == "jazzy"
