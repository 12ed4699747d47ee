"""The figures a replay recording shows a person: predicted vs measured head z, error, injury.

Read from what the node *published* (the recording's ``/predicted/*`` topics) and the measured
topics recorded beside them, not re-simulated. Times are from ``t_zero`` (impact) when given.
Margin wrench layout (SPEC §6, README): force = (shear, 0, axial) N, torque = (1 − Nij,
moment N·m, DRI limit − DRI running).
"""

from __future__ import annotations

import numpy as np

from .. import bagio
from ..errors import UserError
from ..model import G

NEEDED = ("/predicted/head/imu", "/predicted/neck/joint_states", "/predicted/injury/margin",
          "/predicted/neck/load")
DRI_LIMIT = 18.0       # the margin wrench's torque.z is DRI_LIMIT − DRI (injury/tolerances.yaml)


def _peak(series, column, t_ref, fn=np.argmax):
    k = int(fn(column))
    return float(column[k]), float((series.t[k] - t_ref) * 1e3)


def summarize_recording(out, t_zero=None) -> dict:
    """Peak predicted vs measured head z, compression, margins, error figures from a recording.

    Head z is specific force (+1 G at rest upright, what an accelerometer reads); the
    ``*_gravity_removed`` figures subtract 1 G, the convention of the published L7 peaks.
    """
    rec = bagio.read_bag(out)
    for topic in NEEDED:
        if not len(rec.get(topic)):
            raise UserError(f"{out}: the recording has no {topic} messages (see the replay's "
                            f"logs beside it)")
    pred = rec.get("/predicted/head/imu")
    s = {"recording": str(out)}
    t_ref = t_zero if t_zero is not None else float(pred.t[0])
    v, t = _peak(pred, pred.values["lin"][:, 2], t_ref)
    s["predicted_head_z_peak_G"], s["predicted_head_z_peak_t_ms"] = v / G, t
    s["samples_predicted"] = len(pred)
    if "/head/imu" in rec.series and len(rec.series["/head/imu"]):
        m = rec.series["/head/imu"]
        v, t = _peak(m, m.values["lin"][:, 2], t_ref)
        s["measured_head_z_peak_G"], s["measured_head_z_peak_t_ms"] = v / G, t
        common, ip, im = np.intersect1d(np.round(pred.t * 1e6), np.round(m.t * 1e6),
                                        return_indices=True)
        after = pred.t[ip] >= t_ref
        e = pred.values["lin"][ip, 2][after] - m.values["lin"][im, 2][after]
        s["rms_error_head_z_m_s2"] = float(np.sqrt(np.mean(e ** 2))) if e.size else None
        s["samples_paired"] = int(len(common))
        s["samples_in_error"] = int(e.size)
    j = rec.get("/predicted/neck/joint_states")
    v, t = _peak(j, j.values["position"][:, 0], t_ref)     # slip, + compression (SPEC §6)
    s["max_compression_in"], s["max_compression_mm"] = v / 0.0254, v * 1e3
    s["max_compression_t_ms"] = t
    mg, load = rec.get("/predicted/injury/margin"), rec.get("/predicted/neck/load")
    for key, part, col in (("axial_N", "force", 2), ("shear_N", "force", 0),
                           ("moment_Nm", "torque", 1), ("nij", "torque", 0)):
        v, t = _peak(mg, mg.values[part][:, col], t_ref, np.argmin)
        s[f"min_margin_{key}"] = {"value": v, "t_ms": t}
    k = int(np.argmin(mg.values["torque"][:, 0]))
    fz, my = load.values["force"][k, 2], load.values["torque"][k, 1]
    s["nij_peak"] = {"value": float(1.0 - mg.values["torque"][k, 0]),
                     "t_ms": s["min_margin_nij"]["t_ms"],
                     "mode": ("T" if fz >= 0 else "C") + ("F" if my >= 0 else "E")}
    v, t = _peak(load, load.values["force"][:, 2], t_ref, np.argmin)
    s["max_neck_compression_force_N"] = {"value": -v, "t_ms": t}
    s["dri"] = float(DRI_LIMIT - mg.values["torque"][-1, 2])
    s["dri_limit"] = DRI_LIMIT
    return s
