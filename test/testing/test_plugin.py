"""The shipped pytest plugin (atb_neck_ros.testing): registered under pytest11, cheap to load
(no rclpy), and its node fixture fails a test whose node did not stop cleanly."""

import importlib.metadata
import subprocess
import sys
import textwrap

import pytest


def test_registered_as_pytest11_entry_point():
    eps = importlib.metadata.entry_points(group="pytest11")
    assert "atb_neck_ros.testing.plugin" in {e.value for e in eps}


def test_loading_the_plugin_does_not_import_rclpy():
    p = subprocess.run([sys.executable, "-c", "import sys, atb_neck_ros.testing.plugin; "
                        "print(sorted(m for m in sys.modules if m.startswith(('rclpy', "
                        "'rosbags', 'scipy', 'matplotlib'))))"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def _run_inner(tmp_path, body):
    (tmp_path / "test_inner.py").write_text(textwrap.dedent(body))
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "-p", "no:warnings", "test_inner.py"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)


def test_node_fixture_fails_a_test_whose_node_died_and_passes_a_clean_one(tmp_path):
    pytest.importorskip("rclpy")
    p = _run_inner(tmp_path, """
        def test_killed(head_neck_node):
            head_neck_node().kill()          # not a clean stop: the fixture must say so

        def test_clean(head_neck_node, ros_node):
            p = head_neck_node()
            assert ros_node.count_publishers("/predicted/head/imu") >= 1
    """)
    assert "2 passed, 1 error" in p.stdout, p.stdout[-3000:]     # test_killed: teardown error
    assert "head_neck_node exited during the test with code -9" in p.stdout


def test_node_fixture_reports_a_bad_params_file(tmp_path):
    pytest.importorskip("rclpy")
    (tmp_path / "bad.yaml").write_text("atb_neck:\n  ros__parameters:\n    effects:\n"
                                       "      slip_joint: {enabled: true, k1: -1.0, c1: 1.0}\n")
    p = _run_inner(tmp_path, """
        def test_bad(head_neck_node):
            head_neck_node("bad.yaml")
    """)
    assert "1 failed" in p.stdout and "effects.slip_joint.k1" in p.stdout, p.stdout[-3000:]
