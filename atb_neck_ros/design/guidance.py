"""Published head-supported-mass guidance beside the model's envelope (``guidance.yaml``).

Each guide is in its own frame (``design/frames.py``): the USAF fixed-wing limits as a box
(mass ≤ M for a CG inside x, z ranges from the condyles), the USAARL curves (mass vs one CG
offset from the tragion, ``usaarl_hsm.yaml``: a third party's digitisation of the published
figure, not the primary report, ±3 mm / ±0.1 kg) as points. The model's limit is an added
mass dm at an offset from its head CG; the guidance speaks of the whole head-supported mass
(HSM), so the model's HSM is L7's own helmet + mask (part of its head segment, thesis §5.2,
when the segments are L7's: :func:`carries_l7_helmet`) plus any helmet in the config plus dm,
at their combined CG (:func:`model_hsm`). A positive ``model_minus_guidance_kg`` means the
model allows more than the guide (looser; its limit lies above the curve), negative less
(stricter; below).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from ..model.segments import L7
from . import frames

THIRD_PARTY = ("a third party's digitisation of the published figure (Rash et al. 2009 "
               "Fig. 17-11), not the primary report (USAARL 98-14)")


@dataclass(frozen=True)
class Guide:
    name: str
    title: str
    source: str
    verified: bool
    checked: str
    frame: str
    kind: str                      # "box" | "curve"
    mass_max_kg: float | None = None
    x_m: tuple | None = None
    z_m: tuple | None = None
    axis: str | None = None
    points: tuple = ()             # ((offset_m, mass_kg), ...)
    digitising: str = ""

    def allowed_kg(self, x: float, z: float):
        """The guide's largest HSM at a CG (x, z) in its frame; None where it says nothing
        (a curve with no points, or beyond its points); 0.0 outside a box."""
        if self.kind == "box":
            inside = self.x_m[0] <= x <= self.x_m[1] and self.z_m[0] <= z <= self.z_m[1]
            return self.mass_max_kg if inside else 0.0
        if not self.points:
            return None
        off = z if self.axis == "z" else x
        p = np.array(self.points, float)
        if not p[0, 0] <= off <= p[-1, 0]:
            return None
        return float(np.interp(off, p[:, 0], p[:, 1]))


def usaarl_guides(doc: dict) -> dict:
    """The two USAARL curves of ``usaarl_hsm.yaml`` as guides in the tragion frame (m, kg):
    ``usaarl_longitudinal`` (allowed mass vs CG forward) as read; ``usaarl_vertical`` (the
    highest CG vs mass, non-increasing) turned into the largest mass allowed at a CG height:
    m(z) = max{m : z_max(m) ≥ z}, i.e. the curve's points with the axes swapped, its flat part
    (52 mm up to 1.75 kg) kept at its end. Above its highest point it accepts no mass; that
    region is not compared (``allowed_kg`` None), as below 0 mm where the figure ends."""
    src = f"{doc['source']}; {THIRD_PARTY}"
    lon = [(x * 1e-3, m) for x, m in doc["longitudinal"]["points_mm_kg"]]
    vert = sorted({(z * 1e-3, m) for m, z in doc["vertical"]["points_kg_mm"]
                   if m == max(mm for mm, zz in doc["vertical"]["points_kg_mm"] if zz == z)})
    checked = ("the points were read off the book's figure by a third party (stated accuracy "
               "±3 mm, ±0.1 kg); the primary report was not read")
    return {
        "usaarl_longitudinal": Guide(
            "usaarl_longitudinal", "USAARL HSM curve: allowable head-worn mass vs CG forward "
            "of the tragion (rotary wing)", src, False, checked, doc["frame"], "curve",
            axis="x", points=tuple(lon), digitising=doc["digitising"]),
        "usaarl_vertical": Guide(
            "usaarl_vertical", "USAARL HSM curve: highest CG above the tragion vs head-worn "
            "mass (rotary wing), as the mass allowed at a CG height", src, False, checked,
            doc["frame"], "curve", axis="z", points=tuple(vert),
            digitising=doc["digitising"])}


@lru_cache(maxsize=None)
def guides() -> dict:
    doc = yaml.safe_load(Path(__file__).with_name("guidance.yaml").read_text())
    out = {}
    for name, d in doc.items():
        out[name] = Guide(name, d["title"], d["source"], bool(d["verified"]),
                          " ".join(str(d.get("checked", "")).split()), d["frame"], d["kind"],
                          d.get("mass_max_kg"), tuple(d["x_m"]) if "x_m" in d else None,
                          tuple(d["z_m"]) if "z_m" in d else None, d.get("axis"),
                          tuple(tuple(p) for p in d.get("points") or ()),
                          d.get("digitising", ""))
    out.update(usaarl_guides(yaml.safe_load(
        Path(__file__).with_name("usaarl_hsm.yaml").read_text())))
    return out


def carries_l7_helmet(segments) -> bool:
    """Whether a head segment is L7's (head + HGU-26/P helmet + MBU-5/P mask, thesis §5.2),
    so that its HSM starts from that helmet; any other head (a volunteer's, unhelmeted) has
    none of its own."""
    return abs(segments.head_mass - L7.head_mass) < 1e-9


def model_hsm(dm: float, dx: float, dz: float, oc_to_head_cg, own_helmet=None,
              l7_helmet: bool = True):
    """(HSM kg, its CG (x, z) from the anatomical origin, m) of the model with ``dm`` added at
    (dx, dz) from its head CG: L7's helmet + mask (frames.HELMET_MASK_MASS at its CG) + the
    config's own helmet ``own_helmet`` = (dm, dx, dz from the L7 head CG) + dm.
    ``oc_to_head_cg``: the base model's head CG from the OC (the config helmet folded in).
    ``l7_helmet`` False: the head carries no helmet of its own (:func:`carries_l7_helmet`).
    (0, None) when nothing is worn."""
    parts = [(frames.HELMET_MASK_MASS, frames.helmet_mask_cg_anatomical())] if l7_helmet \
        else []
    if own_helmet is not None and own_helmet[0] > 0:
        parts.append((own_helmet[0], frames.from_head_cg("tragion", own_helmet[1],
                                                         own_helmet[2])))
    if dm > 0:
        parts.append((dm, frames.from_head_cg("tragion", dx, dz, oc_to_head_cg)))
    m = sum(p[0] for p in parts)
    if m == 0:
        return 0.0, None
    return m, tuple(sum(p[0] * p[1][i] for p in parts) / m for i in range(2))


def compare(guide: Guide, limits: list, oc_to_head_cg, own_helmet=None,
            which: str = "neck_only", l7_helmet: bool = True) -> dict:
    """Where the model's limit (``which`` variant of each envelope limit line: largest added
    mass) lies against ``guide``, per limit line: the model's HSM and its CG in the guide's
    frame, what the guide allows there, the difference (+ looser, − stricter)."""
    rows = []
    for lim in limits:
        v = lim[which] if which else lim
        dm = v["dm_limit_kg"]
        row = {"drive": lim["drive"], "posture_deg": lim["posture_deg"], "dx_m": lim["dx_m"],
               "dz_m": lim["dz_m"], "cg_x_m": lim.get("cg_x_m", lim["dx_m"]),
               "cg_z_m": lim.get("cg_z_m", lim["dz_m"]), "model_dm_kg": dm,
               "beyond_grid": v["beyond_grid"]}
        m, cg = (None, None) if dm is None else model_hsm(dm, lim["dx_m"], lim["dz_m"],
                                                           oc_to_head_cg, own_helmet, l7_helmet)
        if cg is not None:
            ax, az = cg
            x, z = frames.anatomical_to_frame(guide.frame, ax, az, oc_to_head_cg)
            g = guide.allowed_kg(x, z)
            if guide.kind == "box" and g == 0.0:
                g = None        # outside the box: the guide permits no such helmet at all
                row["outside_box"] = True
            row.update({"model_hsm_kg": m, "hsm_cg_x_m": x, "hsm_cg_z_m": z,
                        "guidance_kg": g,
                        "model_minus_guidance_kg": None if g is None else m - g})
        rows.append(row)
    # a limit beyond the grid is a lower bound: its difference says "looser" only when > 0
    diffs = [r["model_minus_guidance_kg"] for r in rows
             if r.get("model_minus_guidance_kg") is not None
             and (not r["beyond_grid"] or r["model_minus_guidance_kg"] > 0)]
    out = {"title": guide.title, "source": guide.source, "verified": guide.verified,
           "checked": guide.checked, "frame": guide.frame, "kind": guide.kind,
           "digitising": guide.digitising, "model_limit": which or "every margin",
           "hsm": " + ".join((["L7's helmet + mask"] if l7_helmet else [])
                             + (["the config's helmet"] if own_helmet else [])
                             + ["added mass"]) if l7_helmet or own_helmet else
           "the added mass", "units": "kg (HSM)", "points": rows}
    if guide.kind == "box":
        out["outside_box"] = sum(1 for r in rows if r.get("outside_box"))
    if not diffs:
        out["verdict"] = "no comparison: " + ("the curve is not digitised" if guide.kind ==
                                             "curve" and not guide.points else
                                             "no model limit falls where the guide speaks")
    else:
        out.update({"compared": len(diffs),
                    "lower_bounds": sum(1 for r in rows if r["beyond_grid"]
                                        and r.get("model_minus_guidance_kg") is not None),
                    "min_model_minus_guidance_kg": min(diffs),
                    "max_model_minus_guidance_kg": max(diffs),
                    "where": where_words(diffs, sum(
                        1 for r in rows if r["beyond_grid"]
                        and (r.get("model_minus_guidance_kg") or 0) > 0)),
                    "verdict": ("model looser everywhere compared" if min(diffs) > 0 else
                                "model stricter everywhere compared" if max(diffs) < 0 else
                                "model looser at some CG offsets, stricter at others")})
    return out


def where_words(diffs, lower_bounds: int = 0) -> str:
    """Where the model's HSM limit lies against a guide, in words with kg: "above the guide
    at 5 of 5 CG points, by +0.12 to +0.80 kg" (+: the model allows more); ``lower_bounds``:
    how many of those are at least that (the model passes the whole mass grid there)."""
    d = np.asarray(diffs, float)
    parts = []
    for sel, word in ((d > 0, "above"), (d < 0, "below")):
        if sel.any():
            lo, hi = (d[sel].min(), d[sel].max()) if word == "above" else \
                (d[sel].max(), d[sel].min())
            parts.append(f"{word} the guide at {int(sel.sum())} of {len(d)} CG points, by "
                         f"{lo:+.2f} to {hi:+.2f} kg")
    if (d == 0).any():
        parts.append(f"on it at {int((d == 0).sum())}")
    if lower_bounds:
        parts.append(f"{lower_bounds} of them by at least that (the model passes the whole "
                     f"mass grid there)")
    return "; ".join(parts)
