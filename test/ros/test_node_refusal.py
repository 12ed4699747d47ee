"""The node refuses a bad parameter file the way the CLI does: one line naming the file, the
parameter, its unit and the allowed range, exit 2 (a real process on the test's private
DDS domain)."""

import os
import subprocess
import sys
from pathlib import Path

from test.atb import cli
from test.ros.harness import ROOT  # noqa: F401  (puts this process on the isolated domain)

NODE = Path(sys.executable).with_name("head_neck_node")
BAD = ("atb_neck:\n  ros__parameters:\n    effects:\n"
       "      slip_joint: {enabled: true, k1: 500000.0, c1: 262.69}\n")


def test_node_refusal_names_file_parameter_unit_and_range(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(BAD)
    node = [str(NODE)] if NODE.exists() else [sys.executable, "-m", "atb_neck_ros.ros.node"]
    p = subprocess.run([*node, "--ros-args", "--params-file", str(cfg)], capture_output=True,
                       text=True, timeout=60, env=dict(os.environ), cwd=ROOT)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2, p.stderr[-2000:]
    assert lines == [f"head_neck_node: error: {cfg}: effects.slip_joint.k1: 500000 N/m is "
                     f"outside [1000, 100000] N/m"], lines
    # the CLI's wording for the same file
    q = cli("simulate", ROOT / "bags" / "l7_drop_10g", "--config", cfg, "-o", tmp_path / "o")
    assert q.returncode == 2
    assert q.stderr.strip().split("error: ", 1)[1] == lines[0].split("error: ", 1)[1]
