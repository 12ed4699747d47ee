"""The figures a replay recording shows a person: predicted vs measured head z, error, injury.

Read from what the node *published* (the recording's ``/predicted/*`` topics) and the measured
topics recorded beside them, not re-simulated, through the same functions as ``compare`` and
``report`` of a recording (``analysis.recordings.recording``: the pass, its channels, its injury
figures with the replay's tolerance set). Times are from impact when the bag says when it was, else
from the onset the node reported.
"""

from __future__ import annotations

import numpy as np

from ... import bagio
from ...errors import UserError
from ...messages import PREDICTED_TOPICS
from ...model import G
from . import recording
from ..evaluation.channels import channels
from ..evaluation.runs import summary


def _peak(t, column, t_ref, fn=np.argmax):
    k = int(fn(column))
    return float(column[k]), float((t[k] - t_ref) * 1e3)


def summarize_recording(out, tolerance: str | None = None) -> dict:
    """Peak predicted vs measured head z, compression, margins, error figures from a recording
    of one pass (a bag played once); ``tolerance``: the tolerance set of the replay's config.

    Head z is specific force (+1 G at rest upright, what an accelerometer reads); the RMS error
    is the unfiltered residual (predicted − measured) on the measured stamps from the time
    reference on.
    """
    rec = bagio.read_bag(out, recorded_order=True)
    for topic in PREDICTED_TOPICS:
        if topic not in rec.series or not len(rec.series[topic]):
            raise UserError(f"{out}: the recording has no {topic} messages (see the replay's "
                            f"logs beside it)")
    run = recording.passes(rec, tolerance=tolerance, measured=False)[0].run
    head = summary(run)
    inj = head["injury"]
    s = {"recording": str(out), "time_reference": run.ref_label,
         "predicted_head_z_peak_G": head["head_fz_peak"]["G"],
         "predicted_head_z_peak_t_ms": head["head_fz_peak"]["t_ms"],
         "samples_predicted": len(run.t)}
    m = run.bag.series.get(recording.MEASURED)
    if m is not None and len(m):
        v, t = _peak(m.t, m.values["lin"][:, 2], run.t_ref)
        s["measured_head_z_peak_G"], s["measured_head_z_peak_t_ms"] = v / G, t
        ch = channels(run)["head_fz"]
        e = ch.residual[ch.t >= run.t_ref]
        s["rms_error_head_z_m_s2"] = float(np.sqrt(np.mean(e ** 2))) if e.size else None
        s["samples_paired"] = int(len(ch.t))
        s["samples_in_error"] = int(e.size)
    s["max_compression_in"] = head["max_compression"]["in"]
    s["max_compression_mm"] = head["max_compression"]["m"] * 1e3
    s["max_compression_t_ms"] = head["max_compression"]["t_ms"]
    for key in ("axial_N", "shear_N", "moment_Nm", "nij"):
        s[f"min_margin_{key}"] = inj[f"min_margin_{key}"]
    s["nij_peak"] = {"value": inj["nij_peak"], "t_ms": inj["nij_t_ms"], "mode": inj["nij_mode"]}
    v, t = _peak(run.t, run.result.neck_fz, run.t_ref, np.argmin)
    s["max_neck_compression_force_N"] = {"value": -v, "t_ms": t}
    s["dri"] = inj["dri"]
    s["dri_limit"] = run.injury["tolerance"].dri_limit
    return s
