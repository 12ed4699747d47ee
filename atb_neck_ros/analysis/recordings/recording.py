"""Post-analysis of a recording: what the model published (``predicted/*``) against what was
measured, pass by pass — no re-simulation, no config (docs/design.md §1 step 2).

A recording of a live session (``atb-neck record --all`` while the node runs and a bag loops)
holds several *passes* of the model. A pass ends where the node started again: a drive stamp
that goes back (the bag looped) or jumps by more than ``max_gap`` (the node resets to
equilibrium on both), or a live parameter change (the node rebuilds its model from the next
drive sample and says so on ``/diagnostics``: ``model_changes``, ``model_since_stamp_ns``,
``model_change``, with ``effects`` naming the effects in force and ``onset_stamp_s`` the
onset its model found). Each pass becomes a :class:`~atb_neck_ros.analysis.evaluation.runs.Run`
whose model result *is* the recorded prediction, so ``compare`` and the report score it with the
same code (channels, window, CFC filter, noise floor) as a run re-simulated from a config.

The torso displacement is not on any predicted topic, so the mask-displacement channel
(``head_disp``) is not scored here.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace

import numpy as np

from ... import bagio
from ... import diagnostics as diag
from ...config import SCALARS, Config
from ...errors import UserError
from ...model.simulator import FIELD, OUTPUT_FIELDS, Result
from . import stamp_gaps as gapsmod
from ..evaluation.compare import WINDOW, compare
from ..evaluation.channels import channels
from ..evaluation.filters import DEFAULT_CFC
from ...model.chain import pitch_of_quaternion
from ..evaluation.running_error import residual_noise
from ..evaluation.runs import Run, injury_of
from ...topics import HEAD_IMU, SEAT_IMU

HEAD = "/predicted/head/imu"
JOINTS = "/predicted/neck/joint_states"
LOAD = "/predicted/neck/load"
MEASURED = HEAD_IMU
DIAGNOSTICS = "/diagnostics"
STATUS = diag.STATUS_SUFFIX           # suffix of the node's DiagnosticStatus name
MAX_GAP = SCALARS["max_gap"][0]       # s, the node's default reset gap
QUIET = 0.02                          # s, the noise floor's segment ends this long before onset
SOURCE = "the recording's predicted topics"
STARTED, LOOPED = "start of recording", "bag looped (drive stamp went back)"


@dataclass
class Pass:
    index: int                 # 1-based, in recorded order
    began: str                 # "start of recording" | "bag looped (stamp went back)" | ...
    effects: str               # effects in force, comma-separated ("" if unknown)
    change: str                # the parameter change that began this model ("" if none)
    model: int                 # live parameter changes before this pass (0: the start model)
    complete: bool             # from a (re)start at a loop or the recording's start, with a
    #                            quiet segment before onset, through the end of the window
    run: Run
    dropped: int = 0           # drive samples the node skipped in this pass (stamp gaps)
    lost: int = 0              # measured samples missing from the recording in this pass
    gaps: gapsmod.Gaps | None = None   # predictions missing against the recorded drive

    @property
    def missing(self) -> str:
        """Where predictions are missing (times from the pass's reference), or ""."""
        g = self.gaps
        if g is None or not g.missing:
            return ""
        return (f"{g.missing} predictions missing against the recorded drive in {g.gaps} "
                f"gaps, longest {g.longest_s * 1e3:.1f} ms at "
                f"{(g.at_s - self.run.t_ref) * 1e3:.1f} ms")

    def unscored(self, window=WINDOW) -> str:
        """Why the filtered metrics (compare) cannot score this pass, or "" if they can: CFC
        filtering needs uniformly sampled measurements, and the window must be covered. Such
        a pass still gets its unfiltered error / noise."""
        if self.lost:
            return f"{self.lost} measured samples lost in the recording"
        t, ref = self.run.t, self.run.t_ref
        if len(t) < 10 or t[0] > ref + window[0] or t[-1] < ref + window[1]:
            return "the pass does not cover the scored window"
        return ""

    @property
    def label(self) -> str:
        return (self.effects or "effects not recorded") + \
            (f" (after {self.change})" if self.change else "")


def has_predictions(bag: bagio.Bag) -> bool:
    return HEAD in bag.topics


def statuses(bag: bagio.Bag) -> list:
    """(log ns, {key: value}) of every head/neck-model status on the recorded /diagnostics."""
    s = bag.series.get(DIAGNOSTICS)
    if s is None:
        return []
    out = []
    for log, msg in zip(s.log_ns.tolist(), s.values["messages"]):
        for st in msg.status:
            if st.name.endswith(STATUS):
                out.append((log, {kv.key: kv.value for kv in st.values}))
    return out


def model_changes(stats: list) -> list:
    """(count, first log ns reporting it, since stamp s, change text) per live change."""
    seen, out = set(), []
    for log, v in stats:
        c = int(v.get(diag.MODEL_CHANGES, 0) or 0)
        if c and c not in seen:
            seen.add(c)
            out.append((c, log, int(v.get(diag.MODEL_SINCE_STAMP_NS, 0)) * 1e-9,
                        v.get(diag.MODEL_CHANGE, "")))
    return out


def boundaries(t, log_ns, changes=(), max_gap=MAX_GAP, at_rest=None) -> list:
    """Pass starts in one recorded topic: [(index, why, model count or None, change)].

    The node resets where its drive stamp goes back or jumps by more than ``max_gap``; a live
    change starts at a sample stamped ``since``. Stamps repeat in a looped bag, so of those
    samples it is one where the model (re)started at static equilibrium (``at_rest``: every
    joint rate exactly 0, docs/design.md §4's initial state), nearest in log time to the status that
    reported the change (log times are receipt times, per topic: only a tie-break)."""
    t, log_ns = np.asarray(t, float), np.asarray(log_ns)
    dt = np.diff(t)
    starts = {0: (STARTED, None, "")}
    for i in np.flatnonzero(dt <= 0.0) + 1:
        starts[int(i)] = (LOOPED, None, "")
    for i in np.flatnonzero(dt > max_gap) + 1:
        starts[int(i)] = (f"drive gap of {dt[i - 1] * 1e3:.0f} ms", None, "")
    for count, log, since, text in changes:
        idx = np.flatnonzero(np.abs(t - since) < 5e-7)
        if at_rest is not None and np.any(at_rest[idx]):
            idx = idx[at_rest[idx]]
        if not len(idx):            # that sample lost by the recorder: the next one recorded
            idx = np.flatnonzero((t[1:] > since) & (t[:-1] < since)) + 1
        if len(idx):
            k = int(idx[np.argmin(np.abs(log_ns[idx] - log))])
            starts[k] = ("parameters changed", count, text)
    return [(i, *starts[i]) for i in sorted(starts)]


def align(t_a, t_b, reach: int = 64) -> np.ndarray:
    """For each sample of stamp sequence ``t_a``, the index of the same stamp in ``t_b`` or −1.

    Both are the same sequence of drive stamps (the node publishes every predicted topic once
    per sample), each recorded in order with a few messages possibly lost; stamps repeat once
    per loop, so a lost message is recognised by finding the stamp within ``reach`` samples."""
    out = np.full(len(t_a), -1)
    i = j = 0
    while i < len(t_a) and j < len(t_b):
        if t_a[i] == t_b[j]:
            out[i] = j
            i, j = i + 1, j + 1
            continue
        ahead_b = np.flatnonzero(t_b[j + 1:j + 1 + reach] == t_a[i])   # lost from a
        ahead_a = np.flatnonzero(t_a[i + 1:i + 1 + reach] == t_b[j])   # lost from b
        if len(ahead_b) and (not len(ahead_a) or ahead_b[0] <= ahead_a[0]):
            j += int(ahead_b[0]) + 1
        elif len(ahead_a):
            i += int(ahead_a[0]) + 1
        else:
            i, j = i + 1, j + 1
    return out


def _aligned(series: bagio.Series, idx: np.ndarray, t: np.ndarray, part: str) -> np.ndarray:
    """``series.values[part]`` at the head samples ``idx`` (−1: lost), lost ones interpolated
    in stamp between their neighbours."""
    v = series.values[part]
    out = np.full((len(idx), v.shape[1]), np.nan)
    ok = idx >= 0
    out[ok] = v[idx[ok]]
    if ok.sum() >= 2 and not ok.all():
        for c in range(v.shape[1]):
            out[~ok, c] = np.interp(t[~ok], t[ok], out[ok, c])
    return out


def _result(head: bagio.Series, sl: slice, others: dict, t_on) -> Result:
    """A model Result whose fields are the recorded predictions (the rest NaN); ``others``:
    topic -> (series, aligned indices of the head samples)."""
    t = head.t[sl]
    data = np.full((len(t), len(OUTPUT_FIELDS)), np.nan)
    data[:, FIELD["t"]] = t
    lin, ang, quat = (head.values[k][sl] for k in ("lin", "ang", "quat"))
    data[:, FIELD["head_fx"]], data[:, FIELD["head_fz"]] = lin[:, 0], lin[:, 2]
    data[:, FIELD["head_rate"]] = ang[:, 1]
    data[:, FIELD["head_pitch"]] = pitch_of_quaternion(quat)
    if JOINTS in others:
        s, idx = others[JOINTS]
        for part, names in (("position", ("slip", "theta1", "theta2")),
                            ("velocity", ("slip_rate", "theta1_rate", "theta2_rate")),
                            ("effort", ("slip_force", "torque1", "torque2"))):
            v = _aligned(s, idx[sl], t, part)
            for k, name in enumerate(names):
                data[:, FIELD[name]] = v[:, k]
    if LOAD in others:
        s, idx = others[LOAD]
        force, torque = _aligned(s, idx[sl], t, "force"), _aligned(s, idx[sl], t, "torque")
        data[:, FIELD["neck_fx"]], data[:, FIELD["neck_fz"]] = force[:, 0], force[:, 2]
        data[:, FIELD["neck_my"]] = torque[:, 1]
    return Result(data, t_on)


def _segments(s: bagio.Series) -> list:
    """(start, stop) of the stretches of a recorded topic whose stamps increase."""
    cut = [0, *(np.flatnonzero(np.diff(s.t) <= 0.0) + 1).tolist(), len(s.t)]
    return list(zip(cut[:-1], cut[1:]))


def _pick(s: bagio.Series, log_mid, t_lo, t_hi) -> np.ndarray:
    """Indices of ``s`` with stamps in [t_lo, t_hi] from one stretch of increasing stamps:
    the one that covers the span best, nearest in log time to ``log_mid`` among equals. (In a
    looped bag every loop carries the same measurements; log times are receipt times, which
    lag differently per topic, so they only break ties.)"""
    best, key = np.array([], int), None
    for a, b in _segments(s):
        k = np.arange(a, b)
        k = k[(s.t[k] >= t_lo - 1e-9) & (s.t[k] <= t_hi + 1e-9)]
        if not len(k):
            continue
        rank = (-len(k), abs(int(s.log_ns[k[len(k) // 2]]) - int(log_mid)))
        if key is None or rank < key:
            best, key = k, rank
    return best


def _missing(t) -> int:
    """Samples missing from stamps ``t`` (gaps in units of the smallest step, minus one)."""
    d = np.diff(t)
    if len(d) == 0 or not d.min() > 0:
        return 0
    return int(np.sum(np.maximum(np.round(d / d.min()) - 1, 0)))


def _ns(t) -> np.ndarray:
    return np.round(np.asarray(t) * 1e9).astype(np.int64)


def prediction_gaps(drive: bagio.Series, t, mid, began, node_up_ns=None) -> gapsmod.Gaps:
    """The pass's predictions (stamps ``t``) against the recorded drive stamps they answer:
    those of the same stretch in [t[0], t[-1]], and, for the recording's first pass, the
    earlier ones recorded once the node was up (its first /diagnostics, ``node_up_ns``)."""
    first = began == STARTED
    k = _pick(drive, mid, -np.inf if first else t[0], t[-1])
    if first:
        k = k[(drive.t[k] >= t[0] - 1e-9) |
              (node_up_ns is not None and drive.log_ns[k] >= node_up_ns)]
    return gapsmod.against(_ns(t), _ns(drive.t[k]))


def _vote(stats, key):
    """The most frequent non-empty value of ``key`` among statuses, or ""."""
    vals = [v[key] for _, v in stats if v.get(key, "")]
    return Counter(vals).most_common(1)[0][0] if vals else ""


def passes(bag: bagio.Bag, window=WINDOW, tolerance: str | None = None,
           measured: bool = True) -> list:
    """The passes of a recording read with ``bagio.read_bag(path, recorded_order=True)``.

    ``tolerance``: the tolerance set the injury figures use (default: the node's default);
    ``measured``: whether the measured topic must be in the recording."""
    tolerance = tolerance or Config().tolerance_set
    if not has_predictions(bag):
        raise UserError(f"{bag.path}: no {HEAD} in the recording, so nothing to analyse "
                        f"without --config (topics present: {', '.join(sorted(bag.topics))})")
    if measured and MEASURED not in bag.series:
        raise UserError(f"{bag.path}: measured topic {MEASURED} not in the recording (topics "
                        f"present: {', '.join(sorted(bag.topics))})")
    head = bag.series[HEAD]
    others = {k: (bag.series[k], align(head.t, bag.series[k].t)) for k in (JOINTS, LOAD)
              if k in bag.series and len(bag.series[k])}
    stats = statuses(bag)
    at_rest = None
    if JOINTS in others:
        s_j, idx_j = others[JOINTS]
        at_rest = (idx_j >= 0) & np.all(s_j.values["velocity"][idx_j] == 0.0, axis=1)
    starts = boundaries(head.t, head.log_ns, model_changes(stats), at_rest=at_rest)
    models = [int(v.get(diag.MODEL_CHANGES, 0) or 0) for _, v in stats]
    drive_topic = _vote(stats, "drive_topic") or SEAT_IMU
    seat = bag.series.get(SEAT_IMU)
    drive = bag.series.get(drive_topic)
    node_up = stats[0][0] if stats else None
    out, model, change = [], min(models, default=0), ""
    for k, (i0, why, count, text) in enumerate(starts):
        i1 = starts[k + 1][0] if k + 1 < len(starts) else len(head.t)
        if count is not None:
            model, change = count, text
        t0, t1 = head.t[i0], head.t[i1 - 1]
        mid = int(head.log_ns[(i0 + i1) // 2])
        same = [(log, v) for (log, v), c in zip(stats, models) if c == model]
        effects = _vote(same, diag.EFFECTS) or (
            f"simulated with {bag.custom['atb_neck_config']}" if not stats and
            bag.custom.get("atb_neck_config") else "")
        # the onset this model reported within the pass's stamps, from the status nearest
        # in log time (loops of one model report the same onset, give or take drops)
        onsets = sorted((abs(log - mid), float(v[diag.ONSET_STAMP_S])) for log, v in same
                        if v.get(diag.ONSET_STAMP_S) and t0 <= float(v[diag.ONSET_STAMP_S]) <= t1)
        t_on = onsets[0][1] if onsets else (float(bag.custom["onset_stamp_s"]) if
                                            bag.custom.get("onset_stamp_s") else None)
        t_zero = bag.t_zero
        if t_zero is None and t_on is None:
            continue                     # a pass that never reached onset has nothing to score
        t_ref, ref_label = (t_zero, "impact") if t_zero is not None else (t_on, "onset")
        series = {}
        if MEASURED in bag.series:
            m = _pick(bag.series[MEASURED], mid, t0, t1)
            meas = bag.series[MEASURED]
            series[MEASURED] = replace(meas, t=meas.t[m], log_ns=meas.log_ns[m], values={
                key: v[m] for key, v in meas.values.items()})
        sl = slice(i0, i1)
        result = _result(head, sl, others, t_on)
        seat_t = seat_fz = None
        if seat is not None:
            ks = _pick(seat, mid, t0, t1)
            if len(ks) > 1:
                seat_t, seat_fz = seat.t[ks], seat.values["lin"][ks, 2]
        inj = injury_of(result, tolerance, head.t[sl], seat_t, seat_fz)
        inj["dri_channel"] = SEAT_IMU if seat_t is not None else None
        pass_bag = bagio.Bag(bag.path, bag.topics, series, bag.custom)
        cfg = replace(Config(), drive_topic=drive_topic, source=SOURCE, tolerance_set=tolerance)
        run = Run(pass_bag, cfg, drive_topic, head.t[sl], None, result, inj, t_ref, ref_label)
        # a pass the node began mid-record (a live change, a gap) starts from an equilibrium
        # the record was not in: partial, whatever it covers
        complete = t_on is not None and t0 < t_on - QUIET - 0.01 and \
            t1 >= t_ref + window[1] and why in (STARTED, LOOPED)
        holes = None if drive is None or drive.log_ns is None else \
            prediction_gaps(drive, head.t[sl], mid, why, node_up)
        out.append(Pass(len(out) + 1, why, effects, change, model,
                        complete and not (holes and holes.missing), run,
                        _missing(head.t[sl]),
                        _missing(series[MEASURED].t) if series else 0, holes))
    if not out:
        raise UserError(f"{bag.path}: no pass of the recording reaches onset (no "
                        f"{DIAGNOSTICS} with onset_stamp_s and no test_time_zero_ns)")
    return out


def recording_gaps(bag: bagio.Bag) -> dict:
    """{topic: Gaps} of a recording read in recorded order
    (analysis.recordings.stamp_gaps.of_recording): the drive topic and when the node was up from
    its /diagnostics; the predicted topics checked are those recorded (or all, if the node ran and
    none was)."""
    from ...messages import PREDICTED_TOPICS
    stats = statuses(bag)
    stamps = {n: _ns(s.t) for n, s in bag.series.items() if len(s.t) == len(s.log_ns)
              and n != DIAGNOSTICS and (len(s.t) or n in PREDICTED_TOPICS)}
    logs = {n: bag.series[n].log_ns for n in stamps}
    predicted = [t for t in PREDICTED_TOPICS if t in bag.topics] or \
        (list(PREDICTED_TOPICS) if stats else [])
    return gapsmod.of_recording(stamps, logs, _vote(stats[-20:], "drive_topic") or None,
                                stats[0][0] if stats else None, predicted)


def read_passes(path, tolerance: str | None = None, measured: bool = True) -> list:
    return passes(bagio.read_bag(path, recorded_order=True), tolerance=tolerance,
                  measured=measured)


def over_noise(run, window=WINDOW) -> dict:
    """Per channel, the RMS of the unfiltered residual over the scored window in units of the
    residual's own noise floor before onset (docs/design.md §7.2; what the node shows live and the
    fits minimise). 1 is a model as good as the noise allows. A pass without 20 quiet samples
    before onset (it began later) has no floor, so no figure."""
    out = {}
    t_end = min(run.t_ref, run.result.t_on if run.result.t_on is not None else run.t_ref)
    for name, ch in channels(run).items():
        sel = (ch.t >= run.t_ref + window[0]) & (ch.t <= run.t_ref + window[1])
        if sel.sum() >= 10 and np.sum(ch.t < t_end - QUIET) >= 20:
            out[name] = float(np.sqrt(np.mean(ch.residual[sel] ** 2))
                              / residual_noise(ch.t, ch.residual, t_end))
    return out


def scores(passes_, cfc=DEFAULT_CFC, window=WINDOW, progress=None) -> list:
    """Per pass: its labels, ``compare`` of its run (CFC-filtered metrics), each channel's
    error in units of its noise floor (:func:`over_noise`) and the combined figure
    √(mean over channels of (RMS/σ)²)."""
    out = []
    for p in passes_:
        if progress:
            progress(f"scoring pass {p.index} of {len(passes_)}")
        why = p.unscored(window)
        c = None if why else compare(p.run, cfc=cfc, window=window)
        over = over_noise(p.run, window)        # unfiltered: also where samples were lost
        out.append({"pass": p.index, "began": p.began, "effects": p.effects,
                    "change": p.change, "model": p.model, "complete": bool(p.complete),
                    "samples": int(len(p.run.t)), "dropped": p.dropped, "lost": p.lost,
                    "missing_predictions": p.gaps.missing if p.gaps else None,
                    "incomplete": p.missing,
                    "unscored": why,
                    "time_reference": p.run.ref_label,
                    "rms_over_noise": over,
                    "combined_over_noise": float(np.sqrt(np.mean(np.square(list(over.values())))))
                    if over else None,
                    "compare": c})
    return out
