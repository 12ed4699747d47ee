"""`atb-neck compare`: per measured channel, metrics and failure windows (docs/design.md §1 step 3)."""

from __future__ import annotations

from ...topics import HEAD_IMU
from . import record_frame
from .channels import OUT_OF_SCOPE, channels, noise_sigma
from .filters import DEFAULT_CFC
from .metrics import channel_metrics, failure_windows
from .runs import field_criteria

WINDOW = (0.0, 0.30)     # s from the time reference, the span scored


def compare(run, cfc=DEFAULT_CFC, window=WINDOW) -> dict:
    chs = channels(run)
    out = {"bag": str(run.bag.path), "config": run.cfg.source, "drive_topic": run.drive_topic,
           "time_reference": run.ref_label, "filter": {"sae_j211_cfc": cfc},
           "window_ms": [window[0] * 1e3, window[1] * 1e3], "channels": {},
           "out_of_scope": {}, "failure_windows": []}
    if run.reconstruction:
        out["provenance"] = run.reconstruction
    gaps = getattr(run, "gaps", [])
    if gaps:
        out["unmeasured"] = [g.as_dict() for g in gaps]
    for name, ch in chs.items():
        sigma = noise_sigma(ch, run.t_ref, run.result.t_on)
        m = channel_metrics(ch, run.t_ref, window, cfc)
        if "error" in m:            # e.g. a recording cut before the window: say so, no figures
            out.setdefault("skipped", {})[name] = m["error"]
            continue
        m["noise_sigma"] = sigma
        out["channels"][name] = m
        out["failure_windows"] += failure_windows(ch, sigma, run.t_ref, cfc=cfc)
    meas = run.bag.series.get(HEAD_IMU)
    if meas is not None and abs(meas.values["lin"][:, 1]).max() > 0:
        out["out_of_scope"]["head_fy"] = OUT_OF_SCOPE["head_fy"]
    out["failure_windows"].sort(key=lambda w: -w["energy"])
    out.update(field_criteria(run))
    in_record = record_frame.scores(run, run.cfg.measured_topic)
    if in_record is not None:
        out["record_frame"] = in_record
    return out
