#!/usr/bin/env python
"""Wall time of the L7 diagnosis and of the whole L7 ladder (l7_slip driven from /seat/imu;
the L7 bag is a reconstruction from published peaks, not the original recording).

Targets (docs/benchmarks.md): `diagnose` ≤ 3 s, `ladder` ≤ 15 s on this 2-core machine, with the
same verdicts and fitted values (within their 1 σ) as before. Every run is a fresh process
pool, as `atb-neck diagnose` pays it; the first run of a process includes the compiled
kernel's loading (and its JIT compilation when the on-disk cache is cold). The ratio to one
`simulate` of the same bag (read + physics, median, same run) says how many model runs the
diagnosis costs.

    benchmarks/bench_diagnose.py [--runs 3] [--record FILE] [--check FILE] [--no-ladder]

``--record`` writes verdicts and fitted values (with 1 σ) as JSON; ``--check`` compares this
run's against such a file: the same verdicts and chains, every fitted value within the
larger of the two 1-σ uncertainties.
"""

import argparse
import json
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import reference_seconds  # noqa: E402

from atb_neck_ros import config  # noqa: E402
from atb_neck_ros.analysis.identification.diagnosis import diagnose  # noqa: E402
from atb_neck_ros.analysis.identification.ladder import ladder  # noqa: E402
from atb_neck_ros.analysis.evaluation.runs import run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "l7_drop_10g"
TARGET_DIAGNOSE_S, TARGET_LADDER_S = 3.0, 15.0
TARGET_DIAGNOSE_REF, TARGET_LADDER_REF = 0.2, 0.6     # of one pure-Python RK4 simulation


def _cands(d):
    return [{"effect": c["effect"], "params": c["params"], "sigma": c["uncertainty"],
             "delta_bic": c["delta_bic"]} for c in d["candidates"]]


def _digest(d, steps):
    out = {"diagnose": {"verdict": {k: d["verdict"].get(k) for k in
                                    ("missing_effect", "confidence", "greedy_chain")},
                        "candidates": _cands(d)}}
    if steps is not None:
        out["ladder"] = [{"added": s["added"], "confidence": s["confidence"],
                          "total_rms_over_noise": s.get("total_rms_over_noise"),
                          "candidates": _cands(s["diagnosis"]) if "diagnosis" in s else None}
                         for s in steps]
    return out


def _compare_cands(where, old, new, problems):
    for o, n in zip(old or [], new or []):
        if o["effect"] != n["effect"]:
            problems.append(f"{where}: candidate order {o['effect']} -> {n['effect']}")
            continue
        for k, v in o["params"].items():
            # 1 σ, or rounding for a coefficient resting on its bound with σ = 0
            s = max(o["sigma"].get(k, 0.0), n["sigma"].get(k, 0.0), 1e-9 * (1 + abs(v)))
            if k in o["sigma"] and abs(n["params"][k] - v) > s:
                problems.append(f"{where}: {o['effect']}.{k} {v:.6g} -> {n['params'][k]:.6g}"
                                f" (1 σ {s:.3g})")


def compare(old, new) -> list:
    problems = []
    if old["diagnose"]["verdict"] != new["diagnose"]["verdict"]:
        problems.append(f"diagnose verdict {old['diagnose']['verdict']} -> "
                        f"{new['diagnose']['verdict']}")
    _compare_cands("diagnose", old["diagnose"]["candidates"], new["diagnose"]["candidates"],
                   problems)
    if "ladder" in old and "ladder" in new:
        so, sn = old["ladder"], new["ladder"]
        if [(s["added"], s["confidence"]) for s in so] != \
                [(s["added"], s["confidence"]) for s in sn]:
            problems.append(f"ladder {[s['added'] for s in so]} -> {[s['added'] for s in sn]}")
        for k, (a, b) in enumerate(zip(so, sn)):
            _compare_cands(f"ladder step {k}", a["candidates"], b["candidates"], problems)
    return problems


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--record")
    ap.add_argument("--check")
    ap.add_argument("--no-ladder", action="store_true")
    a = ap.parse_args()
    cfg = replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
    quiet = dict(progress=lambda m: None)
    times, sims, lad = [], [], []
    d = steps = None
    tic = time.perf_counter()
    run(cfg, BAG)                 # the first model run of the process loads the kernel
    warm = time.perf_counter() - tic
    for _ in range(a.runs):
        tic = time.perf_counter()
        r0 = run(cfg, BAG)
        sims.append(time.perf_counter() - tic)
        tic = time.perf_counter()
        d = diagnose(run(cfg, BAG), **quiet)
        times.append(time.perf_counter() - tic)
    if not a.no_ladder:
        for _ in range(max(1, a.runs // 2)):
            tic = time.perf_counter()
            steps = ladder(run(cfg, BAG))
            lad.append(time.perf_counter() - tic)
    v = d["verdict"]
    ref = reference_seconds()
    med, sim = statistics.median(times), statistics.median(sims)
    print(f"one simulate of the L7 bag (read + physics + injury): median {sim * 1e3:.1f} ms; "
          f"the process's first: {warm:.2f} s (compiled kernel loaded from its cache, or "
          f"compiled when the cache is cold) - add it to a diagnosis in a fresh process")
    print(f"diagnose L7: median {med:.2f} s (runs: {', '.join(f'{t:.2f}' for t in times)}; "
          f"target ≤ {TARGET_DIAGNOSE_S:g} s) = {med / sim:.0f}× one simulate = "
          f"{med / ref:.2f} of the pure-Python RK4 reference ({ref:.2f} s in this run; target "
          f"≤ {TARGET_DIAGNOSE_REF:g}); verdict {v['missing_effect']} ({v['confidence']})")
    if lad:
        print(f"ladder L7: median {statistics.median(lad):.2f} s (runs: "
              f"{', '.join(f'{t:.2f}' for t in lad)}; target ≤ {TARGET_LADDER_S:g} s) = "
              f"{statistics.median(lad) / ref:.2f} of the reference (target ≤ "
              f"{TARGET_LADDER_REF:g}): "
              + " -> ".join(f"{s['added']} ({s['confidence']})" for s in steps[1:]))
    digest = _digest(d, steps)
    if a.record:
        Path(a.record).write_text(json.dumps(digest, indent=1))
    if a.check:
        problems = compare(json.loads(Path(a.check).read_text()), digest)
        print("same verdicts and fitted values (within 1 σ) as " + a.check if not problems
              else "DIFFERS from " + a.check + ":\n  " + "\n  ".join(problems))
        return 1 if problems else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
