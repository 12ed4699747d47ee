#!/usr/bin/env python
"""Start-up to first output of the commands a user types, on the L7 bag (0.6 s): `atb-neck
--help`, `atb-neck simulate` and `atb-neck compare`, each a fresh process as typed, against a
bare `python -c "import numpy"` timed in the same rounds (benchmarks/reference.py).

Target (docs/benchmarks.md): simulate and compare within 3x the bare numpy import.

    benchmarks/bench_startup.py [--rounds 7] [--against DIR]

``--against DIR`` times another checkout's commands too (its code on this interpreter,
interleaved in the same rounds), e.g. ``git worktree add /tmp/before main``.
"""

import argparse
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import (L7_BAG, L7_CONFIG, cli_command, median_interleaved,  # noqa: E402
                       numpy_command)

TARGET = 3.0


NAMES = ("--help", "simulate", "compare")


def commands(tmp: Path, cli: list, tag: str = "") -> dict:
    count = iter(range(10 ** 6))
    return {"--help" + tag: cli + ["--help"],
            "simulate" + tag: lambda: cli + ["simulate", str(L7_BAG), "--config",
                                             str(L7_CONFIG), "-o",
                                             str(tmp / f"out{tag}{next(count)}")],
            "compare" + tag: cli + ["compare", str(L7_BAG), "--config", str(L7_CONFIG)]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--against", metavar="DIR")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_startup_") as d:
        cmds = {"import numpy": numpy_command(), **commands(Path(d), cli_command())}
        if a.against:
            cmds.update(commands(Path(d), cli_command(a.against), " (against)"))
        med = median_interleaved(cmds, a.rounds, first_output=True)
    base = med["import numpy"]
    print(f"load average {os.getloadavg()[0]:.1f}; medians of {a.rounds} interleaved rounds, "
          f"to the first byte on stdout")
    print(f"bare `python -c \"import numpy\"`: {base:.3f} s")
    for name in NAMES:
        r = med[name] / base
        goal = f"target <= {TARGET:g}x" if name != "--help" else "no heavy import"
        was = med.get(name + " (against)")
        print(f"atb-neck {name}: {med[name]:.3f} s = {r:.1f}x numpy ({goal}"
              + (", met" if name == "--help" or r <= TARGET else ", NOT met") + ")"
              + ("" if was is None else f"; {a.against}: {was:.3f} s = {was / base:.1f}x"))


if __name__ == "__main__":
    main()
