"""`atb-neck run --ros-args --params-file CFG` (the README's form of `ros2 run atb_neck_ros
head_neck_node`): the installed command starts the node with that params file; SIGINT exits 0."""

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from test.ros.harness import ROOT, call

pytest.importorskip("rclpy")
ATB_NECK = Path(sys.executable).with_name("atb-neck")


@pytest.mark.readme("atb-neck run")
@pytest.mark.skipif(not ATB_NECK.exists(), reason="atb-neck console script not installed")
def test_run_starts_the_node_with_the_params_file(ros_domain, ros_node, tmp_path):
    from rcl_interfaces.srv import GetParameters
    log = tmp_path / "run.log"
    with open(log, "w") as fh:
        p = subprocess.Popen([str(ATB_NECK), "run", "--ros-args", "--params-file",
                              str(ROOT / "config" / "l7_slip.yaml")], cwd=tmp_path,
                             env=ros_domain.environ(), stdout=fh, stderr=subprocess.STDOUT,
                             start_new_session=True)
    try:
        cli = ros_node.create_client(GetParameters, "/atb_neck/get_parameters")
        got = call(ros_node, cli, GetParameters.Request(names=["drive_topic"]))
        assert got.values[0].string_value == "/chest/imu", log.read_text()   # l7_slip's
        p.send_signal(signal.SIGINT)
        assert p.wait(5) == 0, log.read_text()[-2000:]
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert "driving from /chest/imu" in log.read_text()
