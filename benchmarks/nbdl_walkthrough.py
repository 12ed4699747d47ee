"""The seven volunteers' walk-through as a user types it (docs/volunteers.md), timed whole:
import the seven, ladder each from the typical model, the population of the seven, the helmet
envelope from it. Target: ≤ 5 min on this machine (2 cores).

    .venv/bin/python benchmarks/nbdl_walkthrough.py [--work DIR]

Runs in a scratch copy of config/ and data/nbdl/ (``--work``, default a temporary folder) and
prints each stage's wall time, the whole and the target, and each ladder's last line.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ATB = [sys.executable, "-m", "atb_neck_ros.cli"]
TESTS = ("1635", "1636", "1637", "1638", "1639", "1641", "1644")
TARGET_S = 300.0
POPULATION = ("population --subjects config/subjects/nbdl.yaml --config config/nbdl_typical.yaml "
              "-o out/nbdl_population --params effects.neck_pitch.S1 effects.neck_pitch.V1 "
              "effects.head_pitch.S1 effects.slip_joint.k1 effects.slip_joint.c1")
ENVELOPE = ("envelope --population out/nbdl_population/population.json --config "
            "config/nbdl_typical.yaml --drive-bag out/nbdl/1644 --cg-frame tragion "
            "--cg-x=-0.02:0.08:0.025 --cg-z 0,0.025,0.05 --mass 0:3:0.5 "
            "--population-subjects 50 -o out/nbdl_envelope")


def _run(cwd, args) -> str:
    p = subprocess.run(ATB + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"failed: atb-neck {' '.join(args)}\n{p.stderr[-2000:]}")
    return p.stdout


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, help="scratch folder (default: a temporary one)")
    a = ap.parse_args()
    work = a.work or Path(tempfile.mkdtemp(prefix="nbdl_walk_"))
    shutil.copytree(ROOT / "config", work / "config", dirs_exist_ok=True)
    shutil.copytree(ROOT / "data" / "nbdl", work / "data" / "nbdl", dirs_exist_ok=True)
    stages, last = {}, {}
    t0 = time.perf_counter()
    for t in TESTS:
        _run(work, ["import", f"data/nbdl/15g/nbdl_15g_{t}.csv", "--map",
                    "config/import/nbdl.yaml", "-o", f"out/nbdl/{t}"])
    stages["import seven"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    for t in TESTS:
        out = _run(work, ["ladder", f"out/nbdl/{t}", "--config", "config/nbdl_typical.yaml"])
        last[t] = next((ln for ln in out.splitlines() if ln.startswith("verdict")), "")
    stages["ladder seven"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    _run(work, POPULATION.split())
    stages["population"] = time.perf_counter() - t2
    t3 = time.perf_counter()
    _run(work, ENVELOPE.split())
    stages["envelope"] = time.perf_counter() - t3
    whole = time.perf_counter() - t0
    for t, ln in last.items():
        print(f"ladder {t}: {ln[:110]}")
    print(", ".join(f"{k} {v:.1f} s" for k, v in stages.items()))
    print(f"whole walk-through {whole:.1f} s; target ≤ {TARGET_S:.0f} s: "
          f"{'met' if whole <= TARGET_S else 'not met'} (in {work})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
