#!/usr/bin/env python
"""`atb-neck simulate` end to end (read + physics + injury + write) on a generated 30 s, 1 kHz
seat-drop bag (benchmarks/drive_load.py; synthetic, 5 topics, 120 000 messages in), and its
peak memory on a 10-minute bag.

Targets (docs/benchmarks.md): ≥ 100× real time for l7_slip, ≥ 30× with every library effect;
`simulate` on a 10-minute bag under 500 MB peak RSS. Reported, medians of REPEATS:
* in-process: `cmd_simulate` as the CLI calls it, after imports (wall and CPU time);
* the whole command as a user types it (a fresh interpreter: start-up, imports, the compiled
  kernel's cache load) — wall time;
* baseline in the same run: copying the input bag's files (shutil.copytree), the I/O floor.

    benchmarks/bench_simulate.py [--memory-only | --no-memory]
    benchmarks/bench_simulate.py --marginal [--rounds 4] [--against DIR]

``--marginal``: the command as typed on the 0.6 s L7 bag and on the 30 s bag, interleaved
round after round (with ``--against DIR``, another checkout's code on this interpreter in the
same rounds, e.g. an older commit in a ``git worktree``): the 30 s bag's extra wall time is
the per-sample cost, given as a real-time rate and against one pure-Python RK4 simulation of
L7 timed in the same run (benchmarks/reference.py). Target: ≥ 300× real time, and each
sample ≥ 1 000× cheaper than the pure-Python step.
"""

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from argparse import Namespace
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from drive_load import write_drop_bag  # noqa: E402
from reference import (L7_BAG, cli_command, median_interleaved,  # noqa: E402
                       reference_seconds)

from atb_neck_ros import config  # noqa: E402
from atb_neck_ros.cli.model import cmd_simulate  # noqa: E402
from atb_neck_ros.model.effects import REGISTRY  # noqa: E402

REPEATS = 5
SECONDS, MEMORY_SECONDS = 30.0, 600.0
TARGETS = {"l7_slip": 100.0, "every effect": 30.0}
MEMORY_TARGET_MB = 500.0
MARGINAL_RT, MARGINAL_VS_REFERENCE = 300.0, 1000.0


def _configs(tmp):
    slip = ROOT / "config" / "l7_slip.yaml"
    every = tmp / "every_effect.yaml"
    cfg = config.load(slip)
    spec = cfg.spec
    for name, eff in REGISTRY.items():
        spec = spec.with_effect(name, {**eff.typical(), **spec.effects.get(name, {})})
    config.dump(cfg.with_spec(spec), every, header="every library effect (bench_simulate)")
    return {"l7_slip": slip, "every effect": every}


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def _in_process(bag, cfg, out):
    def go():
        sys_stdout = sys.stdout
        sys.stdout = open("/dev/null", "w")
        try:
            cmd_simulate(Namespace(bag=str(bag), config=str(cfg), drive="/seat/imu",
                                   output=str(out), json=True))
        finally:
            sys.stdout.close()
            sys.stdout = sys_stdout
    return _timed(go)


def _command(bag, cfg, out):
    exe = Path(sys.executable).with_name("atb-neck")
    cmd = ([str(exe)] if exe.exists() else [sys.executable, "-m", "atb_neck_ros.cli"]) + [
        "simulate", str(bag), "--config", str(cfg), "--drive", "/seat/imu", "-o", str(out)]
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    tic = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    wall = time.perf_counter() - tic
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    _command.cpu = (after.ru_utime - ru.ru_utime) + (after.ru_stime - ru.ru_stime)
    return wall


def speed(tmp):
    bag = tmp / "drop_30s"
    write_drop_bag(bag, SECONDS)
    size = sum(f.stat().st_size for f in bag.iterdir()) / 1e6
    print(f"input: {SECONDS:g} s at 1 kHz, 5 topics, {size:.0f} MB (synthetic seat drops)")
    copies = [_timed(lambda k=k: shutil.copytree(bag, tmp / f"copy{k}"))[0]
              for k in range(REPEATS)]
    base = statistics.median(copies)
    print(f"baseline, copying the bag: {base * 1e3:.0f} ms")
    cfgs = _configs(tmp)
    _in_process(bag, cfgs["l7_slip"], tmp / "warm")          # kernel compiled or loaded
    for name, cfg in cfgs.items():
        walls, cpus, cmds = [], [], []
        for k in range(REPEATS):
            w, c = _in_process(bag, cfg, tmp / f"{name}_{k}".replace(" ", "_"))
            walls.append(w)
            cpus.append(c)
        cmd_cpu = []
        for k in range(3):
            cmds.append(_command(bag, cfg, tmp / f"{name}_cmd{k}".replace(" ", "_")))
            cmd_cpu.append(_command.cpu)
        w, c, cm, cc = (statistics.median(x) for x in (walls, cpus, cmds, cmd_cpu))
        print(f"simulate {name}: in-process {w * 1e3:.0f} ms wall = {SECONDS / w:.0f}x real "
              f"time (CPU {c * 1e3:.0f} ms = {SECONDS / c:.0f}x; target >= "
              f"{TARGETS[name]:g}x), {w / base:.1f}x the bag copy; whole command "
              f"{cm:.2f} s = {SECONDS / cm:.0f}x real time (CPU {cc:.2f} s = "
              f"{SECONDS / cc:.0f}x, start-up and imports included)")


def memory(tmp):
    bag = tmp / "drop_10min"
    write_drop_bag(bag, MEMORY_SECONDS)
    size = sum(f.stat().st_size for f in bag.iterdir()) / 1e6
    cfg = ROOT / "config" / "l7_slip.yaml"
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    wall = _command(bag, cfg, tmp / "mem_out")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    note = "" if peak > before / 1024.0 else " (an earlier child's peak: upper bound)"
    print(f"simulate l7_slip on a {MEMORY_SECONDS / 60:g}-minute bag ({size:.0f} MB in): peak "
          f"RSS {peak:.0f} MB{note} (target < {MEMORY_TARGET_MB:g} MB), {wall:.1f} s")


def _marginal_commands(tmp, bags, tree, tag):
    count = iter(range(10 ** 6))
    cli = cli_command(tree)
    cfg = (Path(tree) if tree else ROOT) / "config" / "l7_slip.yaml"
    return {f"{name}{tag}": (lambda bag=bag: cli + [
        "simulate", str(bag), "--config", str(cfg), "--drive", "/seat/imu",
        "-o", str(tmp / f"m{tag.strip()}{next(count)}")]) for name, bag in bags.items()}


def marginal(tmp, rounds, against=None):
    long_bag = tmp / "drop_30s"
    write_drop_bag(long_bag, SECONDS)
    bags = {"0.6 s": L7_BAG, "30 s": long_bag}
    cmds = _marginal_commands(tmp, bags, None, "")
    if against:
        cmds.update(_marginal_commands(tmp, bags, against, " (against)"))
    ref = reference_seconds()
    med = median_interleaved(cmds, rounds)
    ref_per_sample = ref / 600.0                       # L7: 600 drive samples
    extra_samples = SECONDS * 1000.0 - 600.0
    print(f"load average {os.getloadavg()[0]:.1f}; medians of {rounds} interleaved rounds; "
          f"pure-Python RK4 of L7 in this run: {ref:.2f} s ({ref_per_sample * 1e6:.0f} µs a "
          f"sample)")
    for tag in ("", " (against)") if against else ("",):
        extra = med["30 s" + tag] - med["0.6 s" + tag]
        per = extra / extra_samples
        who = f"{against}" if tag else "this tree"
        print(f"{who}: 0.6 s bag {med['0.6 s' + tag]:.2f} s, 30 s bag {med['30 s' + tag]:.2f} "
              f"s: {extra:.2f} s more = {(SECONDS - 0.6) / extra:.0f}x real time (target >= "
              f"{MARGINAL_RT:g}x), a sample {per * 1e6:.1f} µs = 1/"
              f"{ref_per_sample / per:.0f} of the pure-Python step (target 1/"
              f"{MARGINAL_VS_REFERENCE:g})")
    if against:
        a = med["30 s (against)"] - med["0.6 s (against)"]
        b = med["30 s"] - med["0.6 s"]
        print(f"per sample: this tree {b / a:.2f}x the cost of {against}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--memory-only", action="store_true")
    ap.add_argument("--no-memory", action="store_true")
    ap.add_argument("--marginal", action="store_true")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--against", metavar="DIR")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_simulate_") as d:
        tmp = Path(d)
        if a.marginal:
            return marginal(tmp, a.rounds, a.against)
        if not a.no_memory:
            memory(tmp)          # first: the children's peak RSS is this command's
        if not a.memory_only:
            speed(tmp)


if __name__ == "__main__":
    main()
