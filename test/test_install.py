"""The venv the two commands build: the executables are on PATH after the README's one
activation step, and refreshing an up-to-date venv installs nothing."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv"
pytestmark = pytest.mark.skipif(Path(sys.prefix).resolve() != VENV.resolve(),
                                reason="checks the suite's own .venv (built by scripts/venv)")


def _clean_env():
    """A shell as a new user opens it: no venv active, nothing on PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep)
                                  if Path(p).resolve() != (VENV / "bin").resolve())
    return env


@pytest.mark.readme(". .venv/bin/activate")
def test_activation_puts_both_executables_on_path():
    p = subprocess.run(["bash", "-c", ". .venv/bin/activate && command -v atb-neck && "
                        "command -v head_neck_node && atb-neck --help"], cwd=ROOT,
                       env=_clean_env(), capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    lines = p.stdout.splitlines()
    assert Path(lines[0]) == VENV / "bin" / "atb-neck"
    assert Path(lines[1]) == VENV / "bin" / "head_neck_node"
    assert "usage: atb-neck" in p.stdout and "replay" in p.stdout
    for exe in lines[:2]:                                 # run by the venv's interpreter
        assert Path(exe).read_text().splitlines()[0].startswith(f"#!{VENV}/bin/python")


def test_refresh_of_an_up_to_date_venv_installs_nothing():
    p = subprocess.run([str(ROOT / "scripts" / "venv")], cwd=ROOT, env=_clean_env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "installing" not in p.stderr and "creating" not in p.stderr
