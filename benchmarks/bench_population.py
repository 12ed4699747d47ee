#!/usr/bin/env python
"""Wall time of the whole `atb-neck population` command on the shipped nine-subject SYNTHETIC
cohort (`atb-neck make-bags --cohort`, 27 records: 27 fits + 81 leave-one-subject-out
predictions + the population model and its plots), on the local pool (2 processes) and on a
Dask LocalCluster (2 worker processes, started by the command: its start-up is timed, as a
user pays it). Target (docs/benchmarks.md): ≤ 60 s on this 2-core machine.

Each repeat runs both engines in turn, cold (a fresh output directory: nothing cached), as a
subprocess (interpreter start-up and imports included); median, p99 and max over repeats,
the machine's load average before and after. The two engines' population parameters are
compared (they must be identical). Each repeat also times the yardstick of
benchmarks/reference.py (one pure-Python RK4 simulation of L7, 4.8 s on a normal day) in the
same rounds: the target, ≤ 10 s on a normal day, is ≤ 10 / 4.8 = 2.1 of it.

    benchmarks/bench_population.py [--repeat 5] [--loaded] [--engines pool,dask]

``--loaded`` only labels the report: say so when other work shares the machine.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import reference_seconds  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 60.0
TARGET_REF = 10.0 / 4.8           # ≤ 10 s on a normal day, in reference simulations
CMD = [sys.executable, "-m", "atb_neck_ros.cli"]


def once(cohort: Path, engine: str, tmp: Path):
    out = Path(tempfile.mkdtemp(dir=tmp)) / "pop"
    args = ["population", "--subjects", str(cohort / "subjects.yaml"), "--config",
            str(ROOT / "config" / "l7_fitted.yaml"), "-o", str(out)]
    args += ["--jobs", "2"] if engine == "pool" else ["--dask-local", "2"]
    t0 = time.perf_counter()
    p = subprocess.run(CMD + args, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    assert p.returncode == 0, p.stderr[-2000:]
    return dt, json.loads((out / "population.json").read_text())["parameters"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--loaded", action="store_true")
    ap.add_argument("--engines", default="pool,dask")
    a = ap.parse_args()
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cohort = tmp / "cohort"
        subprocess.run(CMD + ["make-bags", "--cohort", str(cohort)], check=True,
                       capture_output=True)
        times = {e: [] for e in a.engines.split(",")}
        params, refs = {}, []
        for _ in range(a.repeat):
            refs.append(reference_seconds())
            for engine in times:
                dt, par = once(cohort, engine, tmp)
                times[engine].append(dt)
                params[engine] = par
    load1 = os.getloadavg()
    same = len({json.dumps(p, sort_keys=True) for p in params.values()}) == 1
    ref = statistics.median(refs)
    print(f"atb-neck population on the nine-subject SYNTHETIC cohort, {a.repeat} cold runs per "
          f"engine; load average {load0[0]:.2f} before, {load1[0]:.2f} after"
          + (" (machine shared with other work)" if a.loaded else ""))
    for engine, ts in times.items():
        med, p99, mx = statistics.median(ts), float(np.percentile(ts, 99)), max(ts)
        print(f"  {engine:5s} median {med:6.1f} s  p99 {p99:6.1f} s  max {mx:6.1f} s  "
              f"target ≤ {TARGET_S:.0f} s: {'met' if mx <= TARGET_S else 'NOT met'}; "
              f"= {med / ref:.2f} of the reference ({ref:.2f} s, median of the same rounds; "
              f"target ≤ {TARGET_REF:.1f}: {'met' if med / ref <= TARGET_REF else 'NOT met'})")
    if len(params) > 1:
        print(f"  the engines' population parameters identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
