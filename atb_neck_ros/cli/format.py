"""Text for a person at a terminal: small aligned tables, a progress line, the replay summary.

Nothing here computes a figure; it lays out what ``analysis`` computed, with units on every
number. Progress refreshes in place on a terminal and prints a few plain lines when piped.
"""

from __future__ import annotations

import math
import sys
import time

from ..model import G

MODE_NAMES = {"TF": "tension–flexion", "TE": "tension–extension",
              "CF": "compression–flexion", "CE": "compression–extension"}


def table(rows, header=None, indent="  ") -> list[str]:
    """Rows of cells (str) as left-aligned columns; a rule under the header."""
    rows = [list(map(str, r)) for r in rows]
    allr = ([list(header)] if header else []) + rows
    widths = [max(len(r[i]) for r in allr if i < len(r)) for i in range(max(map(len, allr)))]

    def line(r):
        return (indent + "  ".join(c.ljust(w) for c, w in zip(r, widths))).rstrip()
    out = []
    if header:
        out += [line(header), indent + "  ".join("─" * w for w in widths)]
    return out + [line(r) for r in rows]


class Progress:
    """``progress(elapsed_s, expected_s)``: one line refreshed in place on a TTY; piped, a line
    every ``every_s`` of elapsed time. ``log(msg)`` prints a line below it; ``done()`` ends
    the line."""

    def __init__(self, label, stream=None, every_s=2.0):
        self.label, self.stream, self.every = label, stream or sys.stdout, every_s
        self.tty = self.stream.isatty()
        self.next, self.used = 0.0, False

    def __call__(self, elapsed, expected):
        text = f"{self.label}: {elapsed:5.1f} s elapsed (bag {expected:.1f} s + start-up)"
        if self.tty:
            self.stream.write("\r" + text + "\033[K")
            self.stream.flush()
        elif elapsed >= self.next:
            print(text, file=self.stream, flush=True)
            self.next = elapsed + self.every
        self.used = True

    def log(self, msg):
        self.done()
        print(msg, file=self.stream, flush=True)

    def done(self):
        if self.tty and self.used:
            self.stream.write("\n")
            self.stream.flush()
        self.used = False


def replay_header(bag_path, bag, cfg_path, cfg, out) -> list[str]:
    """What is replayed (and that a reconstruction is one), the config, the node."""
    span = max(float(s.t[-1] - s.t[0]) for s in bag.series.values() if len(s))
    subject = bag.custom.get("subject", "")
    lines = ["Replay: a recorded test played through the live head_neck_node, compared with "
             "what the node predicts", ""]
    rows = [("bag", f"{bag_path}  ({span:.2f} s; {', '.join(sorted(bag.topics))})")]
    if subject:
        rows.append(("", subject))
    if bag.custom.get("provenance"):
        rows.append(("", f"NOTE: this bag is {bag.custom['provenance']}"))
    rows.append(("config", f"{cfg_path}  (drive {cfg.drive_topic}; effects: "
                 f"{', '.join(cfg.spec.effects) or 'none'})"))
    rows.append(("node", "head_neck_node, with a recorder and a bag player, on a private DDS "
                 "domain (loopback only)"))
    rows.append(("recording", str(out)))
    return lines + table(rows) + [""]


def _at(d, fmt, unit):
    return f"{d['value']:{fmt}} {unit} at {d['t_ms']:.0f} ms"


def replay_table(s) -> list[str]:
    """The comparison as a table: predicted vs measured head z, error, compression, injury."""
    ref = s.get("time_reference", "impact")
    rows = [("head z peak (specific force)",
             f"{s['predicted_head_z_peak_G']:.2f} G at {s['predicted_head_z_peak_t_ms']:.0f} ms",
             f"{s['measured_head_z_peak_G']:.2f} G at {s['measured_head_z_peak_t_ms']:.0f} ms"
             if "measured_head_z_peak_G" in s else "not in the bag"),
            ("head z peak (gravity removed)", f"{s['predicted_head_z_peak_G'] - 1:.2f} G",
             f"{s['measured_head_z_peak_G'] - 1:.2f} G" if "measured_head_z_peak_G" in s
             else "")]
    if s.get("rms_error_head_z_m_s2") is not None:
        e = s["rms_error_head_z_m_s2"]
        rows.append(("head z RMS error", f"{e:.3f} m/s² ({e / G:.4f} G)",
                     f"over {s['samples_in_error']} samples from {ref}"))
    elif "measured_head_z_peak_G" in s:
        rows.append(("head z RMS error", "n/a", f"no predicted sample paired with a measured "
                     f"one after {ref}"))
    if "samples_drive" in s:
        rows.append(("node outputs", f"{s['samples_predicted']} predicted samples",
                     f"one per drive sample: {s['samples_drive']} on {s['drive_topic']} in the bag"))
    rec = {t: c for t, c in (s.get("recorded") or {}).items() if c.get("expected") is not None}
    if rec:                  # per-topic recorded/expected counts, when the replay reports them
        short = [f"{t} {c['recorded']} of {c['expected']}" for t, c in rec.items()
                 if c["recorded"] < c["expected"]]
        rows.append(("recording", "INCOMPLETE" if short else "complete",
                     "; ".join(short) if short else f"every expected message on {len(rec)} "
                     "topics"))
    rows.append(("max neck compression (slip)",
                 f"{s['max_compression_in']:.3f} in ({s['max_compression_mm']:.1f} mm) at "
                 f"{s['max_compression_t_ms']:.0f} ms", ""))
    n = s["nij_peak"]
    rows.append(("peak Nij", f"{n['value']:.3f} [1] at {n['t_ms']:.0f} ms",
                 f"{MODE_NAMES.get(n['mode'], n['mode'])}; limit 1"))
    rows.append(("DRI (seat IMU)", f"{s['dri']:.2f} [1]", f"limit {s['dri_limit']:.0f}"))
    rows.append(("min margin, axial force", _at(s["min_margin_axial_N"], ".0f", "N"),
                 "to the tension/compression limit"))
    rows.append(("min margin, shear force", _at(s["min_margin_shear_N"], ".0f", "N"), ""))
    rows.append(("min margin, moment", _at(s["min_margin_moment_Nm"], ".1f", "N·m"), ""))
    rows.append(("min margin, 1 − Nij", _at(s["min_margin_nij"], ".3f", "[1]"), ""))
    head = f"comparison (times from {ref}; head z is what the IMU reads, +1 G at rest)"
    return [head] + table(rows, header=("quantity", "predicted (node)", "measured / note"))


def replay_next(s, bag_path, cfg_path) -> list[str]:
    """Where the recording is, and the exact command that makes a report."""
    rec = s["recording"]
    return ["", "next", *table([
        ("recording", f"{rec}  (rosbag2 MCAP: the bag's topics + everything the node "
                      f"published; logs in {rec}_logs)"),
        ("report", f"atb-neck report {bag_path} --config {cfg_path} -o {rec}_report.html")])]


# an estimate of what is left rests on at least this many finished items, and this share of
# them: the first items carry the pool's start-up (a 4 s sweep's first line said ~2440 s)
ETA_AFTER, ETA_AFTER_SHARE = 5, 0.05


def eta_needs(total) -> int:
    """How many of ``total`` items must be finished before what is left is estimated."""
    return max(ETA_AFTER, math.ceil(ETA_AFTER_SHARE * total))


class RunsProgress:
    """``progress(done, total)`` over a sweep's runs: one stderr line, rewritten on a terminal,
    every 10 % otherwise, with the elapsed time and, once a few runs are done
    (:func:`eta_needs`), an estimate of what is left."""

    def __init__(self, label):
        self.label, self.t0, self.last = label, time.perf_counter(), -1
        self.tty = sys.stderr.isatty()
        self.first = None                   # (done, elapsed) at the first call: the start-up

    def __call__(self, done, total):
        el = time.perf_counter() - self.t0
        self.first = self.first or (done, el)
        pct = int(100 * done / total)
        if not self.tty and pct // 10 == self.last // 10 and done != total:
            return
        if self.tty and pct == self.last and done != total:
            return
        self.last = pct
        n0, t0 = self.first                 # the rate since then leaves the start-up out
        left = f", ~{(el - t0) / (done - n0) * (total - done):.0f} s left" \
            if done - n0 >= eta_needs(total) and done < total else ""
        msg = f"{self.label}: {done}/{total} runs ({pct} %), {el:.1f} s elapsed{left}"
        print(("\r" + msg) if self.tty else msg, end="\n" if not self.tty or done == total
              else "", file=sys.stderr, flush=True)


def duration(s) -> str:
    """Seconds as a person reads them ("3 min 05 s"); "?" when unknown."""
    if s is None:
        return "?"
    s = int(round(s))
    return f"{s // 3600} h {s % 3600 // 60:02d} min" if s >= 3600 else \
        (f"{s // 60} min {s % 60:02d} s" if s >= 60 else f"{s} s")


class BatchProgress:
    """The batch engine's progress callback: a line per failed record (naming it) and, at most
    once a second on large batches, done/total, failures, cache hits, records/min and the ETA."""

    def __init__(self):
        self.last = 0.0

    def __call__(self, done, total, failed, cached, rate, eta, res):
        if res is not None and res["status"] != "ok":
            print(f"batch: failed {res['name']}: {res['error']}", file=sys.stderr, flush=True)
        now = time.monotonic()
        if done < total and now - self.last < 1.0 and total > 100:
            return
        self.last = now
        pct = 100.0 * done / total
        need = eta_needs(total - cached)
        known = done - cached >= need
        speed = f"{rate:.1f} records/min" if rate and known else "-- records/min"
        when = "ETA 0 s" if done >= total else \
            (f"ETA {duration(eta)}" if known else f"ETA after {need} records computed")
        print(f"batch: {done}/{total} records ({pct:.0f} %), {failed} failed, {cached} from "
              f"cache; {speed}; {when}", file=sys.stderr, flush=True)
