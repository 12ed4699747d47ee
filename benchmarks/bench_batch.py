#!/usr/bin/env python
"""Throughput of `atb-neck batch compare` on N L7-sized records (the L7 reconstruction, a
reconstruction from published peaks, listed N times under distinct names), on the local pool
with 1 and 2 workers and on a Dask LocalCluster with 2 worker processes (127.0.0.1).

Targets (docs/benchmarks.md): records/min reported for N = 1000; the speed-up from 1 to 2
workers ≥ 1.8×; the LocalCluster within 15 % of the local pool with the same workers. Each
run starts cold (a fresh output directory: nothing cached; a fresh pool or cluster, whose
start-up is part of the time, as a user pays it); --repeat rounds run the three engines in
turn (so a change of the machine's load hits them alike), medians over rounds. Beside the wall
time, the CPU seconds per record (summed over the records, inside the workers): on a shared
machine the wall-time ratios say more about the other users than about the engines, the CPU
per record does not. The results tables of every engine are compared byte for byte.

    benchmarks/bench_batch.py [--records 1000] [--repeat 1] [--task compare] [--loaded]
                              [--engines pool1,pool2,dask]

``--loaded`` only labels the report: say so when other work shares the machine.
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference import reference_seconds  # noqa: E402

from atb_neck_ros import config  # noqa: E402
from atb_neck_ros.analysis.cohort import batch  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "l7_drop_10g"
TARGET_SPEEDUP, TARGET_DASK = 1.8, 0.15
TARGET_CPU_VS_REFERENCE = 0.02      # CPU per record / one pure-Python RK4 simulation of L7


def subjects_file(path: Path, n: int) -> Path:
    rel = os.path.relpath(BAG, path.parent)
    recs = "\n".join(f"  - {{bag: {rel}, subject: L7, name: l7_{k:05d}}}" for k in range(n))
    path.write_text(f"subjects: [{{id: L7}}]\nrecords:\n{recs}\n")
    return path


def once(jobs, engine, tmp: Path):
    out = Path(tempfile.mkdtemp(dir=tmp))
    client = cluster = None
    t0 = time.perf_counter()
    if engine == "dask":
        client, cluster = batch.dask_client(local_workers=2)
    try:
        s = batch.run_batch(jobs, out, workers=1 if engine == "pool1" else 2, client=client)
    finally:
        if client is not None:
            client.close()
            cluster.close()
    dt = time.perf_counter() - t0
    assert not s["failed"], s["failed"]
    cpu = statistics.median(r["cpu_seconds"] for r in s["results"])
    return dt, cpu, (out / "results.csv").read_bytes()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--task", default="compare", choices=batch.TASKS)
    ap.add_argument("--loaded", action="store_true", help="label: the machine was shared")
    ap.add_argument("--engines", default="pool1,pool2,dask",
                    help="comma-separated subset of pool1,pool2,dask (a long N = 1000 run in "
                         "parts; the ratios need the engines they compare)")
    a = ap.parse_args(argv)
    unknown = set(a.engines.split(",")) - {"pool1", "pool2", "dask"}
    if unknown:                  # once() would time an unknown name as the 2-worker pool
        ap.error(f"--engines: unknown {', '.join(sorted(unknown))} (pool1, pool2, dask)")
    cfg = config.load(ROOT / "config" / "l7_fitted.yaml")
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        jobs = batch.jobs([str(subjects_file(tmp / "s.yaml", a.records))], a.task, cfg)
        runs, cpus, tables = {}, {}, {}
        for k in range(a.repeat):
            for engine in a.engines.split(","):
                dt, cpu, table = once(jobs, engine, tmp)
                runs.setdefault(engine, []).append(dt)
                cpus.setdefault(engine, []).append(cpu)
                tables.setdefault(engine, table)
                print(f"round {k + 1} {engine}: {dt:.1f} s ({a.records / dt * 60:.1f} "
                      f"records/min; median CPU {cpu:.3f} s/record)", file=sys.stderr,
                      flush=True)
        times = {e: statistics.median(v) for e, v in runs.items()}
        cpu_s = {e: statistics.median(v) for e, v in cpus.items()}
    rate = {k: a.records / v * 60.0 for k, v in times.items()}
    speedup = times["pool1"] / times["pool2"] if {"pool1", "pool2"} <= set(times) else None
    dask_vs_pool = times["dask"] / times["pool2"] - 1.0 if {"dask", "pool2"} <= set(times) \
        else None
    same = len({tables[e] for e in tables}) == 1
    report = {"task": a.task, "records": a.records, "repeat": a.repeat,
              "cores": os.cpu_count(), "machine": "loaded (shared)" if a.loaded else "idle",
              "seconds_median": times, "records_per_min": rate,
              "cpu_seconds_per_record_median": cpu_s, "seconds_all_runs": runs,
              "speedup_1_to_2_workers": speedup, "target_speedup": TARGET_SPEEDUP,
              "dask_vs_pool_2_workers": dask_vs_pool, "target_dask_within": TARGET_DASK,
              "identical_tables": same}
    print(json.dumps(report, indent=2))
    ref = reference_seconds()
    said = [f"{e} {rate[e]:.1f} records/min (CPU {cpu_s[e]:.3f} s/record = "
            f"{cpu_s[e] / ref:.3f} of the pure-Python RK4 reference, {ref:.2f} s in this run; "
            f"target ≤ {TARGET_CPU_VS_REFERENCE:g})" for e in times]
    if speedup is not None:
        said.append(f"speed-up {speedup:.2f}× (target ≥ {TARGET_SPEEDUP}×)")
    if dask_vs_pool is not None:
        said.append(f"Dask {100 * dask_vs_pool:+.1f} % vs the pool (target within "
                    f"±{100 * TARGET_DASK:.0f} %)")
    print(f"{a.task} on {a.records} L7-sized records ({report['machine']} machine, "
          f"{os.cpu_count()} cores): " + "; ".join(said) + f"; tables identical: {same}",
          file=sys.stderr)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
