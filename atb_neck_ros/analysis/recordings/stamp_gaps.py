"""Holes in a recorded stream: its own stamp steps, or the drive stamps a prediction answers.

The node publishes one message per predicted topic for every drive sample it steps on,
stamped with that sample's stamp, so a predicted topic's stamps are the drive's: a drive stamp
without a prediction is a prediction missing from the recording (lost by the node, or by the
recorder). A stream on its own (a drive, a measurement) has a gap where a stamp step is longer
than 1.5 of its smallest step. Used by ``record`` at stop and by ``compare``/``report`` of a
recording (loud where not lossless).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Gaps:
    messages: int            # messages in the stream
    missing: int = 0         # messages missing (in the stream's own step, or reference stamps)
    gaps: int = 0            # runs of consecutive missing messages
    longest_s: float = 0.0   # s between the messages either side of the longest gap
    at_s: float | None = None    # stamp (s) of the first missing message of the longest gap

    def describe(self, t_zero_s: float = 0.0) -> str:
        if not self.missing:
            return f"{self.messages} messages, 0 gaps"
        return (f"{self.messages} messages, {self.gaps} gaps ({self.missing} messages missing), "
                f"longest {self.longest_s * 1e3:.1f} ms at {(self.at_s - t_zero_s) * 1e3:.1f} ms")


def own_gaps(stamps_ns) -> Gaps:
    """Gaps of a stream against its own smallest step (steps back, a looped bag, are not)."""
    t = np.asarray(stamps_ns, np.int64)
    d = np.diff(t)
    pos = d[d > 0]
    if len(pos) == 0:
        return Gaps(len(t))
    step = pos.min()
    big = np.flatnonzero(d > 1.5 * step)
    if not len(big):
        return Gaps(len(t))
    miss = np.round(d[big] / step).astype(int) - 1
    k = big[np.argmax(d[big])]
    return Gaps(len(t), int(miss.sum()), len(big), float(d[k]) * 1e-9, float(t[k] + step) * 1e-9)


def against(stamps_ns, reference_ns) -> Gaps:
    """Gaps of a stream whose stamps should be every one of ``reference_ns`` (both in order):
    a run of reference stamps the stream lacks is one gap."""
    t = np.asarray(stamps_ns, np.int64)
    ref = np.asarray(reference_ns, np.int64)
    lacking = ~np.isin(ref, t)
    if not lacking.any():
        return Gaps(len(t))
    edges = np.diff(np.r_[0, lacking.astype(np.int8), 0])
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)   # [start, stop)
    lengths = stops - starts
    k = int(np.argmax(lengths))
    a, b = starts[k], stops[k]
    before = ref[a - 1] if a > 0 else ref[a]
    after = ref[b] if b < len(ref) else ref[b - 1]
    return Gaps(len(t), int(lacking.sum()), len(starts), float(after - before) * 1e-9,
                float(ref[a]) * 1e-9)


def of_recording(stamps: dict, logs: dict, drive: str | None, node_up_ns, predicted) -> dict:
    """{topic: Gaps} of a recording (stamps and log times in ns per topic): every stamped
    topic on its own, and each of the ``predicted`` topics (recorded or not) against the drive
    samples it answers: those from the first prediction's stamp on, and earlier ones recorded
    once the node was up (its first /diagnostics, ``node_up_ns``). Key ``"_drive"``: the drive
    topic checked against (the node's ``drive_topic``), when it was recorded."""
    out = {n: own_gaps(v) for n, v in stamps.items() if n != "/diagnostics"}
    if drive not in stamps:
        return out
    out["_drive"] = drive
    d, dlog = np.asarray(stamps[drive], np.int64), np.asarray(logs[drive], np.int64)
    for name in predicted:
        p = np.asarray(stamps.get(name) if stamps.get(name) is not None else [], np.int64)
        if len(p):
            want = ((d >= p.min()) & (d <= p.max())) | ((d < p.min()) & (dlog >= node_up_ns))
        else:               # none at all (the node never got its drive): every one missing
            want = dlog >= node_up_ns
        out[name] = against(p, d[want])
    return out


def missing_lines(report: dict, who: str, predicted) -> list:
    """``WARN:`` lines for the ``predicted`` topics (those checked against the drive) with
    missing predictions."""
    return [f"{who}: WARN: {n} lacks {report[n].missing} predictions of {report['_drive']} "
            f"samples recorded while the node ran (longest gap {report[n].longest_s * 1e3:.1f}"
            f" ms)" for n in predicted if "_drive" in report and n in report
            and report[n].missing]
