#!/usr/bin/env python
"""Wall time of the whole diagnosis of the L7 bag (l7_slip driven from /seat/imu), the
issue's target being ≤ 20 s on this 2-core machine. Median of 3 runs, each a fresh process
pool (as `atb-neck diagnose` pays it)."""

import statistics
import time
from dataclasses import replace
from pathlib import Path

from atb_neck_ros import config
from atb_neck_ros.analysis.diagnosis import diagnose
from atb_neck_ros.analysis.runs import run

ROOT = Path(__file__).resolve().parents[1]


def main():
    cfg = replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
    times = []
    for _ in range(3):
        tic = time.perf_counter()
        d = diagnose(run(cfg, ROOT / "bags" / "l7_drop_10g"), progress=lambda m: None)
        times.append(time.perf_counter() - tic)
    v = d["verdict"]
    print(f"diagnose L7: median {statistics.median(times):.1f} s (runs: "
          f"{', '.join(f'{t:.1f}' for t in times)}); verdict {v['missing_effect']} "
          f"({v['confidence']})")


if __name__ == "__main__":
    main()
