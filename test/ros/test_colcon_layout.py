"""A colcon build of the package lands where `ros2 run atb_neck_ros head_neck_node` looks,
with the ament index marker, and that executable starts and answers."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from test.ros.harness import ROOT, Procs, call

rclpy = pytest.importorskip("rclpy")
COLCON = Path(sys.executable).with_name("colcon")


@pytest.mark.skipif(not COLCON.exists(), reason="colcon not installed in this environment")
def test_colcon_build_and_run(tmp_path):
    src = tmp_path / "ws" / "src" / "atb_neck_ros"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "install", "log", "out", "__pycache__", "*.egg-info", "data"))
    ws = tmp_path / "ws"
    env = dict(os.environ, PATH=f"{COLCON.parent}:{os.environ['PATH']}")
    p = subprocess.run([str(COLCON), "build"], cwd=ws, env=env, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    inst = ws / "install" / "atb_neck_ros"
    exe = inst / "lib" / "atb_neck_ros" / "head_neck_node"
    assert exe.exists() and os.access(exe, os.X_OK)
    assert (inst / "share" / "ament_index" / "resource_index" / "packages" / "atb_neck_ros").exists()
    assert (inst / "share" / "atb_neck_ros" / "package.xml").exists()
    assert (inst / "share" / "atb_neck_ros" / "config" / "l7_slip.yaml").exists()
    site = next((inst / "lib").glob("python3*/site-packages"))
    procs = Procs()
    rclpy.init()
    node = rclpy.create_node("atb_neck_colcon_probe")
    try:
        # the colcon install's site-packages for this child only (not for later tests)
        run_env = dict(os.environ, PYTHONPATH=f"{site}:{os.environ.get('PYTHONPATH', '')}")
        proc = subprocess.Popen([str(exe)], cwd=tmp_path, env=run_env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        procs.procs.append(proc)
        from rcl_interfaces.srv import GetParameters
        cli = node.create_client(GetParameters, "/atb_neck/get_parameters")
        # the install has no compiled-kernel cache yet: the node compiles it before it spins
        got = call(node, cli, GetParameters.Request(names=["drive_topic"]))
        assert got.values[0].string_value == "/seat/imu"
        # it ran from the colcon install, not from the source tree
        assert procs.sigint(proc, 2.0) == 0, procs.tail(proc)
        out = proc.stdout.read()
        assert "driving from /seat/imu" in out
    finally:
        procs.stop_all()
        node.destroy_node()
        rclpy.try_shutdown()
