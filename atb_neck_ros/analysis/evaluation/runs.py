"""Run a config on a bag: the model, the injury criteria and the time reference, together."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import bagio
from ...config import Config
from ...errors import UserError
from ...injury import MODES, dri, margins, nij, tolerance_set
from ...injury.brinkley import brinkley, brinkley_summary
from ...injury.risk import risks
from ...model import G, build, simulate
from ...model.segments import IN
from ...model.simulator import Result
from . import unmeasured
from ...topics import SEAT_IMU


@dataclass
class Run:
    bag: bagio.Bag
    cfg: Config
    drive_topic: str
    t: np.ndarray              # drive stamps, s
    drive: np.ndarray          # N×3 m/s²
    result: Result
    injury: dict               # arrays and scalars, see injury_of
    t_ref: float               # impact (test time zero) if known, else onset, s
    ref_label: str             # "impact" | "onset"
    drive_rate: np.ndarray | None = None   # pitch rate the driven segment follows, rad/s

    @property
    def reconstruction(self) -> str | None:
        return self.bag.meta("provenance")

    @property
    def gaps(self) -> list:
        """The axes this record lacks that matter to the analysis (`unmeasured.gaps`)."""
        if not hasattr(self, "_gaps"):
            self._gaps = unmeasured.gaps(self.bag, self.drive_topic)
        return self._gaps


def injury_of(result: Result, tol_name: str, t, seat_t=None, seat_fz=None) -> dict:
    """Nij (value, mode), margins and DRI for a model result (docs/design.md §5)."""
    tol = tolerance_set(tol_name)
    value, mode = nij(result.neck_fz, result.neck_my, tol)
    axial, shear, moment, nij_margin = margins(result.neck_fx, result.neck_fz,
                                                result.neck_my, tol)
    out = {"tolerance": tol, "nij": value, "mode": mode, "axial_margin": axial,
           "shear_margin": shear, "moment_margin": moment, "nij_margin": nij_margin,
           "dri": None, "dri_t": None, "dri_channel": None,
           "dri_margin": np.full(len(value), tol.dri_limit)}
    if seat_t is not None:
        out["dri"], out["dri_t"], _, running = dri(seat_t, seat_fz)
        # running DRI at each model sample (the node reports the same live)
        idx = np.clip(np.searchsorted(seat_t, t, side="right") - 1, 0, len(seat_t) - 1)
        out["dri_margin"] = tol.dri_limit - running[idx]
    return out


def run(cfg: Config, bag_path, drive_topic: str | None = None, keep_raw=False,
        spec=None, topics=None) -> Run:
    """Read the bag (only ``topics`` if given), step the model over the drive, compute injury
    figures."""
    topic = drive_topic or cfg.drive_topic
    bag = bagio.read_bag(bag_path, topics=topics, keep_raw=keep_raw)
    s = bag.get(topic)
    if s.msgtype != "sensor_msgs/msg/Imu" or len(s) < 2:
        raise UserError(f"{bag_path}: drive topic {topic} is not a usable "
                              f"sensor_msgs/msg/Imu stream ({len(s)} samples)")
    model = build(spec or cfg.spec)
    w = cfg.pitch_rate(s)
    result = simulate(model, s.t, s.values["lin"], pitch_rate=w)
    seat = bag.series.get(SEAT_IMU)
    seat_src = seat if seat is not None and len(seat) > 1 else s
    inj = injury_of(result, cfg.tolerance_set, s.t, seat_src.t, seat_src.values["lin"][:, 2])
    inj["dri_channel"] = seat_src.topic
    inj["brinkley"] = brinkley(seat_src.t, seat_src.values["lin"])     # same seat record
    t_zero = bag.t_zero
    if t_zero is not None:
        t_ref, label = t_zero, "impact"
    else:
        t_ref, label = (result.t_on if result.t_on is not None else float(s.t[0])), "onset"
    return Run(bag, cfg, topic, s.t, s.values["lin"], result, inj, t_ref, label, w)


def _peak(t, y, t_ref, fn=np.argmax):
    k = int(fn(y))
    return float(y[k]), round(float((t[k] - t_ref) * 1e3), 3)


def summary(r: Run) -> dict:
    """Headline numbers of a run, with units in every key; times in ms from ``t_ref``."""
    res, inj = r.result, r.injury
    t = r.t
    fz_val, fz_t = _peak(t, res.head_fz, r.t_ref)
    fx_val, fx_t = _peak(t, np.abs(res.head_fx), r.t_ref)
    kz = int(np.argmax(res.head_fz))
    k_nij = int(np.argmax(inj["nij"]))

    def min_margin(key):
        k = int(np.argmin(inj[key]))
        return {"value": float(inj[key][k]), "t_ms": round(float((t[k] - r.t_ref) * 1e3), 3)}

    out = {
        "bag": str(r.bag.path), "config": r.cfg.source, "drive_topic": r.drive_topic,
        "time_reference": r.ref_label,
        "t_onset_ms": None if res.t_on is None else round((res.t_on - r.t_ref) * 1e3, 3),
        "head_fz_peak": {"m_s2": fz_val, "G": fz_val / G, "G_gravity_removed": fz_val / G - 1,
                         "t_ms": fz_t,
                         "t_after_onset_ms": None if res.t_on is None else
                         round((t[kz] - res.t_on) * 1e3, 3)},
        "head_fx_peak_abs": {"m_s2": fx_val, "G": fx_val / G, "t_ms": fx_t},
        "max_compression": {"m": float(res.slip.max()), "in": float(res.slip.max() / IN),
                            "t_ms": _peak(t, res.slip, r.t_ref)[1]},
        "max_head_pitch_abs_deg": float(np.degrees(np.abs(res.head_pitch).max())),
        "neck_load": {
            "peak_tension_N": float(max(res.neck_fz.max(), 0.0)),
            "peak_compression_N": float(max(-res.neck_fz.min(), 0.0)),
            "peak_flexion_Nm": float(max(res.neck_my.max(), 0.0)),
            "peak_extension_Nm": float(max(-res.neck_my.min(), 0.0)),
            "peak_shear_N": float(np.abs(res.neck_fx).max()),
        },
        "injury": {
            "tolerance_set": inj["tolerance"].name,
            "nij_peak": float(inj["nij"][k_nij]), "nij_mode": MODES[int(inj["mode"][k_nij])],
            "nij_t_ms": round(float((t[k_nij] - r.t_ref) * 1e3), 3),
            "dri": None if inj["dri"] is None else float(inj["dri"]),
            "dri_channel": inj["dri_channel"],
            "dri_margin": None if inj["dri"] is None else
            float(inj["tolerance"].dri_limit - inj["dri"]),
            "min_margin_axial_N": min_margin("axial_margin"),
            "min_margin_shear_N": min_margin("shear_margin"),
            "min_margin_moment_Nm": min_margin("moment_margin"),
            "min_margin_nij": min_margin("nij_margin"),
        },
    }
    out.update(field_criteria(r))
    if r.reconstruction:
        out["provenance"] = r.reconstruction
    if r.gaps:
        out["unmeasured"] = [g.as_dict() for g in r.gaps]
    return out


def field_criteria(r: Run) -> dict:
    """{"brinkley": ..., "risk": ...}: the field's own yardsticks of a run, for the simulate
    and compare JSON (injury.brinkley, injury.risk)."""
    inj = r.injury
    out = {"risk": risks({"nij": float(inj["nij"].max())})}
    if inj.get("brinkley") is not None:
        out["brinkley"] = brinkley_summary(inj["brinkley"], r.t_ref)
        out["brinkley"]["channel"] = inj["dri_channel"]
    return out


def margin_rows(r: Run):
    """Per-sample (axial, shear, moment, 1 − Nij, DRI margin) for the margin topic."""
    inj = r.injury
    return np.column_stack([inj["axial_margin"], inj["shear_margin"], inj["moment_margin"],
                            inj["nij_margin"], inj["dri_margin"]])
