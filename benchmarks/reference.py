"""The benchmarks' yardsticks, measured in the same run as what they judge (this machine is
shared: its speed drifts 3-6x from one minute to the next, a ratio to a yardstick timed beside
the measurement does not).

* ``reference_seconds``: one plain fixed-step RK4 simulation of the L7 bag (0.6 s, 600 drive
  samples, l7_slip) in pure Python at a fixed step of ``REFERENCE_STEP`` = 10 µs (100 RK4
  steps a sample) — the model's own Python step (``Simulator(model, "python")``: the chain's
  equations, no compiled code), sample by sample over the drive; the process's first
  equilibrium solve (it imports scipy) is done before the clock starts;
* ``numpy_seconds``: a fresh interpreter that only imports numpy (``python -c "import numpy"``).
* ``median_interleaved``: medians of commands timed in turn, round after round, so drift hits
  each alike.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
L7_BAG = ROOT / "bags" / "l7_drop_10g"
L7_CONFIG = ROOT / "config" / "l7_slip.yaml"
REFERENCE_STEP = 1e-5           # s


def reference_seconds(repeats: int = 1) -> float:
    """Median wall time of the pure-Python RK4 simulation of L7 (drive /seat/imu, l7_slip)."""
    from dataclasses import replace

    from atb_neck_ros import bagio, config
    from atb_neck_ros.model import build
    from atb_neck_ros.model.simulator import Simulator
    cfg = config.load(L7_CONFIG)
    s = bagio.read_bag(L7_BAG, topics={"/seat/imu"}).get("/seat/imu")
    t, f = s.t.tolist(), s.values["lin"].tolist()
    model = build(replace(cfg.spec, max_step=REFERENCE_STEP))
    Simulator(model, "python").step(t[0], *f[0])          # scipy imported, not timed
    times = []
    for _ in range(repeats):
        sim = Simulator(model, "python")
        tic = time.perf_counter()
        for tk, (fx, fy, fz) in zip(t, f):
            sim.step(tk, fx, fy, fz)
        times.append(time.perf_counter() - tic)
    return statistics.median(times)


def wall(cmd, cwd=ROOT, first_output=False) -> float:
    """Wall time of a command (to its first byte on stdout when ``first_output``); ``cmd``
    may start with a dict: the environment variables it sets (e.g. PYTHONPATH)."""
    env = None
    if isinstance(cmd[0], dict):
        env, cmd = {**os.environ, **cmd[0]}, cmd[1:]
    tic = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                         env=env)
    if first_output:
        p.stdout.read(1)
        first = time.perf_counter() - tic
    p.stdout.read()
    if p.wait() != 0:
        raise RuntimeError(f"{cmd}: exit {p.returncode}")
    return first if first_output else time.perf_counter() - tic


def cli_command(tree=None) -> list:
    """``atb-neck`` as typed (this venv's console script); with ``tree``, another checkout's
    code under the same interpreter (``python -P -m atb_neck_ros.cli``, PYTHONPATH=tree:
    -P keeps the working directory off sys.path)."""
    if tree is not None:
        return [{"PYTHONPATH": str(tree)}, sys.executable, "-P", "-m", "atb_neck_ros.cli"]
    exe = Path(sys.executable).with_name("atb-neck")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "atb_neck_ros.cli"]


def numpy_command():
    return [sys.executable, "-c", "import numpy"]


def median_interleaved(commands: dict, rounds: int, **kw) -> dict:
    """name -> median wall (s) over ``rounds`` rounds; ``commands``: name -> argv, or a
    callable returning argv (a fresh output path each time)."""
    got = {name: [] for name in commands}
    for _ in range(rounds):
        for name, cmd in commands.items():
            got[name].append(wall(cmd() if callable(cmd) else cmd, **kw))
    return {name: statistics.median(v) for name, v in got.items()}
