#!/usr/bin/env python
"""head_neck_node with a stall trace: how long each callback (drive sample, measured sample,
diagnostics, QoS re-match, parameter set) and each garbage collection took, written as JSON
to $ATB_NECK_TRACE when the node stops. bench_node.py --trace runs it in place of the node,
to find what delays samples (the latency tail), by measurement.
"""

import atexit
import gc
import json
import os
import sys
import time

from atb_neck_ros.ros import node as nodemod

EVENTS = []            # (kind, start perf_counter s, duration s, CPU time s)


def _wrap(cls, name):
    fn = getattr(cls, name)

    def timed(self, *a, **k):
        tic, cpu = time.perf_counter(), time.thread_time()
        try:
            return fn(self, *a, **k)
        finally:
            EVENTS.append((name, tic, time.perf_counter() - tic, time.thread_time() - cpu))
    setattr(cls, name, timed)


for _name in ("_on_drive", "_on_measured", "_publish_diagnostics", "_match_drive_qos",
              "_on_set"):
    if hasattr(nodemod.HeadNeckNode, _name):
        _wrap(nodemod.HeadNeckNode, _name)

_gc = {}


def _on_gc(phase, info):
    if phase == "start":
        _gc["t"], _gc["c"] = time.perf_counter(), time.thread_time()
    elif "t" in _gc:
        EVENTS.append((f"gc gen{info['generation']}", _gc["t"], time.perf_counter() - _gc["t"],
                       time.thread_time() - _gc["c"]))


gc.callbacks.append(_on_gc)


def summary(events, col=2):
    """Per kind: wall (col 2) or CPU (col 3) durations, ms. CPU time shows a callback's own
    cost where a loaded machine's scheduling inflates the wall time."""
    out = {}
    for kind in sorted({e[0] for e in events}):
        d = sorted(e[col] * 1e3 for e in events if e[0] == kind)
        out[kind] = {"n": len(d), "median_ms": d[len(d) // 2],
                     "p99_ms": d[max(0, int(0.99 * len(d)) - 1)], "max_ms": d[-1],
                     "total_ms": sum(d)}
    return out


def _dump():
    path = os.environ.get("ATB_NECK_TRACE")
    if path:
        with open(path, "w") as fh:
            first = min((e[1] for e in EVENTS if e[0] == "_on_drive"), default=None)
            json.dump({"summary": summary(EVENTS), "cpu": summary(EVENTS, 3),
                       "first_drive": first,
                       "slowest": sorted(EVENTS, key=lambda e: -e[2])[:30],
                       "costliest": sorted(EVENTS, key=lambda e: -e[3])[:30]}, fh, indent=1)


atexit.register(_dump)

if __name__ == "__main__":
    sys.exit(nodemod.main())
