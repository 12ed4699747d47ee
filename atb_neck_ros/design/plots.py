"""Envelope figures: peak Nij and axial margin over CG-x × added mass, one column per drive,
with the limit line (every margin ≥ 0, and with the safety factor) and a helmet's design point.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


LINES = ((None, "-", "every margin ≥ 0"), ("with_safety", "--", "every margin, safety {safety:g}"),
         ("neck_only", ":", "neck margins ≥ 0 (no DRI)"),
         ("neck_only_with_safety", "-.", "neck margins, safety {safety:g}"))


XLABEL = {"head_cg": "helmet CG forward of head CG, dx (cm)",
          "oc": "helmet CG forward of the occipital condyle (cm)",
          "tragion": "helmet CG forward of the anatomical origin (cm)"}


def _grid(rows, key, xkey="dx_m"):
    dx = sorted({r[xkey] for r in rows})
    dm = sorted({r["dm_kg"] for r in rows})
    z = np.full((len(dm), len(dx)), np.nan)
    for r in rows:
        z[dm.index(r["dm_kg"]), dx.index(r[xkey])] = r[key]
    return np.array(dx), np.array(dm), z


def _limit_line(lims, drive, posture, dz, which, xkey="dx_m"):
    pts = sorted((lim[xkey], lim[which]["dm_limit_kg"] if which else lim["dm_limit_kg"])
                 for lim in lims if lim["drive"] == drive and lim["posture_deg"] == posture
                 and lim["dz_m"] == dz)
    x = np.array([p[0] for p in pts])
    y = np.array([np.nan if p[1] is None else p[1] for p in pts], float)
    return x, y


def envelope_figures(rows, lims, out_dir, helmet=None, safety=1.0, drives_doc=(),
                     frame="head_cg") -> list:
    """One PNG per (posture, dz) slice, CG-x in ``frame`` (design/frames.py); returns the
    paths written ([] if the grid has fewer than 2 masses or 2 CG-x values: nothing to
    contour)."""
    xkey = "dx_m" if frame == "head_cg" else "cg_x_m"
    x_shift = (rows[0][xkey] - rows[0]["dx_m"]) if rows else 0.0
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if len({r["dm_kg"] for r in rows}) < 2 or len({r["dx_m"] for r in rows}) < 2:
        return []
    drives = list(dict.fromkeys(r["drive"] for r in rows))
    slices = sorted({(r["posture_deg"], r["dz_m"]) for r in rows})
    paths = []
    for posture, dz in slices:
        fig, axes = plt.subplots(2, len(drives), figsize=(3.6 * len(drives) + 0.6, 6.4),
                                 squeeze=False, sharex=True, sharey=True)
        for j, drive in enumerate(drives):
            sel = [r for r in rows if r["drive"] == drive and r["posture_deg"] == posture
                   and r["dz_m"] == dz]
            for i, (key, label, level) in enumerate((("nij_peak", "peak Nij", 1.0),
                                                     ("margin_axial_N", "axial margin (N)",
                                                      0.0))):
                ax = axes[i, j]
                dx, dm, z = _grid(sel, key, xkey)
                cs = ax.contourf(dx * 100, dm, z, levels=12, cmap="viridis_r" if i == 0
                                 else "viridis")
                fig.colorbar(cs, ax=ax, label=label)
                if np.nanmin(z) < level < np.nanmax(z):
                    ax.contour(dx * 100, dm, z, levels=[level], colors="w", linewidths=1.0,
                               linestyles=":")
                for which, style, lab in LINES:
                    if "safety" in (which or "") and safety == 1.0:
                        continue
                    x, y = _limit_line(lims, drive, posture, dz, which, xkey)
                    if np.isfinite(y).any():
                        ax.plot(x * 100, y, "k" + style, lw=1.6,
                                label=lab.format(safety=safety))
                if helmet is not None:
                    ax.plot((helmet[1] + x_shift) * 100, helmet[0], "r*", ms=12,
                            label=f"helmet {helmet[0]:g} kg, dz {helmet[2] * 100:g} cm")
                ax.set_ylim(dm.min(), dm.max())
                if i == 0:
                    dri = next((d["dri"] for d in drives_doc if d["name"] == drive), None)
                    ax.set_title(drive + ("" if dri is None else f" (DRI {dri:.1f})"),
                                 fontsize=9)
                if i == 1:
                    ax.set_xlabel(XLABEL[frame])
                if j == 0:
                    ax.set_ylabel("added mass (kg)")
        axes[0, 0].legend(fontsize=6, loc="upper right")
        zf = dz if frame == "head_cg" else next(r["cg_z_m"] for r in rows if r["dz_m"] == dz)
        fig.suptitle(f"helmet envelope: posture {posture:g}°, CG z {zf * 100:g} cm "
                     f"({frame}) (black: "
                     "largest safe mass, above it a margin is exceeded; white: Nij = 1, "
                     "axial margin 0)", fontsize=8)
        fig.tight_layout()
        name = "envelope.png" if len(slices) == 1 else \
            f"envelope_posture{posture:g}deg_dz{dz * 100:g}cm.png" if frame == "head_cg" else \
            f"envelope_posture{posture:g}deg_{frame}_z{zf * 100:.3g}cm.png"
        path = Path(out_dir) / name
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths


def guidance_figures(guidance: dict, out_dir, frame: str = "head_cg") -> list:
    """Per reference frame of the published guides that have numbers: head-supported mass vs
    its CG fore/aft, the guide (the USAF box; USAARL curves when digitised) beside the model's
    neck-only limit (one line per drive and CG height; filled markers where the model's HSM CG
    height is inside the box's range). Returns the paths written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from .guidance import guides
    paths = []
    for gframe in sorted({g["frame"] for g in guidance.values()}):
        named = {n: g for n, g in guidance.items() if g["frame"] == gframe}
        # on this CG fore/aft axis: the box and the curves drawn against x (a curve against
        # the CG height, usaarl_vertical, is in hsm_figure of a population envelope)
        drawable = [n for n in named if guides()[n].kind == "box"
                    or (guides()[n].points and guides()[n].axis == "x")]
        if not drawable:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        for n in drawable:
            gd = guides()[n]
            if gd.kind == "box":
                ax.add_patch(Rectangle((gd.x_m[0] * 100, 0.0), (gd.x_m[1] - gd.x_m[0]) * 100,
                                       gd.mass_max_kg, fill=False, ec="r", lw=1.8,
                                       label=f"{n}: ≤ {gd.mass_max_kg:.2f} kg, CG z "
                                             f"{gd.z_m[0] * 100:g}–{gd.z_m[1] * 100:g} cm"
                                             + ("" if gd.verified else " (unverified)")))
            else:
                p = np.array(gd.points)
                ax.plot(p[:, 0] * 100, p[:, 1], "r-", label=f"{n} (a third party's digitisation "
                        "of the published figure, not the primary report)")
        box = next((guides()[n] for n in drawable if guides()[n].kind == "box"), None)
        pts = named[drawable[0]]["points"]
        groups: dict = {}
        for r in pts:
            if r.get("model_hsm_kg") is not None:
                groups.setdefault((r["drive"], r["posture_deg"], r["cg_z_m"]), []).append(r)
        for (drive, posture, cz), g in sorted(groups.items()):
            g = sorted(g, key=lambda r: r["hsm_cg_x_m"])
            x = np.array([r["hsm_cg_x_m"] for r in g]) * 100
            y = np.array([r["model_hsm_kg"] for r in g])
            zc = np.array([r["hsm_cg_z_m"] for r in g])
            line, = ax.plot(x, y, "-", lw=1.0, label=f"model, {drive}, added mass at z "
                                                    f"{cz * 100:g} cm ({frame}); HSM CG z "
                                                    f"{zc.min() * 100:.1f}–{zc.max() * 100:.1f} cm")
            inside = np.ones(len(g), bool) if box is None else \
                (zc >= box.z_m[0]) & (zc <= box.z_m[1])
            beyond = np.array([r["beyond_grid"] for r in g])
            for sel, mk in ((~beyond, "o"), (beyond, "^")):     # ^: at least (grid's top)
                ax.plot(x[inside & sel], y[inside & sel], mk, color=line.get_color(), ms=4)
                ax.plot(x[~inside & sel], y[~inside & sel], mk, mfc="none",
                        color=line.get_color(), ms=4)
        ax.set_xlabel(f"head-supported mass CG forward of the {'condyles' if gframe == 'oc' else 'anatomical origin'} (cm)")
        ax.set_ylabel("head-supported mass (kg)")
        ax.set_title(f"guidance vs the model's neck-only limit: HSM = "
                     f"{named[drawable[0]].get('hsm', 'the added mass')}\n(filled: HSM CG "
                     "height inside the box; ^: at least, the grid's top)", fontsize=8)
        ax.legend(fontsize=6, loc="best")
        ax.set_ylim(bottom=0.0)
        fig.tight_layout()
        path = Path(out_dir) / f"guidance_{gframe}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths


def hsm_figure(res: dict, path) -> Path:
    """The helmet question in the tragion frame (a population envelope's result ``res``):
    left, the head-supported mass allowed vs its CG forward of the tragion — the USAARL
    longitudinal curve, the USAF fixed-wing box (moved from the condyles) and the model's
    neck-only limit (the population's, solid; the config's own model, dashed) per CG height;
    right, CG height vs mass — the USAARL vertical curve and the same limits per CG forward.
    The USAARL curves are labelled as a third party's digitisation of the published figure."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from . import frames
    from .guidance import guides
    g = guides()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 7.4))
    lon, ver, box = g["usaarl_longitudinal"], g["usaarl_vertical"], g["usaf_fixed_wing"]
    third = "a third party's digitisation of Rash et al. 2009\nFig. 17-11, ±3 mm / ±0.1 kg: not the primary report"
    p = np.array(lon.points)
    ax.plot(p[:, 0] * 1e3, p[:, 1], "r-", lw=2, label=f"USAARL longitudinal curve ({third})")
    q = np.array(ver.points)
    bx.plot(q[:, 1], q[:, 0] * 1e3, "r-", lw=2, label=f"USAARL vertical curve ({third})")
    bx.plot([0, q[-1, 1]], [q[-1, 0] * 1e3] * 2, "r-", lw=2)        # the flat part
    ox, oz = frames.OC_ANATOMICAL                                   # condyles → tragion
    bxl, bzl = (np.array(box.x_m) + ox) * 1e3, (np.array(box.z_m) + oz) * 1e3
    words = (f"USAF fixed-wing box (quoted, unverified): ≤ {box.mass_max_kg:.2f} kg, CG "
             f"{bzl[0]:.0f}–{bzl[1]:.0f} mm up")
    ax.add_patch(Rectangle((bxl[0], 0), bxl[1] - bxl[0], box.mass_max_kg, fill=False, ec="k",
                           lw=1.5, ls="--", label=words))
    bx.add_patch(Rectangle((0, bzl[0]), box.mass_max_kg, bzl[1] - bzl[0], fill=False, ec="k",
                           lw=1.5, ls="--", label=words.replace("CG", f"CG x {bxl[0]:.0f}–"
                                                                    f"{bxl[1]:.0f} mm,")))
    for who, ls in (("population", "-"), ("config_only", "--")):
        pts = [r for r in res["guidance"][who]["usaarl_longitudinal"]["points"]
               if r.get("model_hsm_kg") is not None]
        label = (f"{res['fraction'] * 100:g} % of the population" if who == "population"
                 else "the typical model alone")
        mk = "^" if all(r["beyond_grid"] for r in pts) else "o"
        for k, z in enumerate(sorted({r["cg_z_m"] for r in pts})):
            rr = sorted((r for r in pts if r["cg_z_m"] == z), key=lambda r: r["hsm_cg_x_m"])
            ax.plot([r["hsm_cg_x_m"] * 1e3 for r in rr], [r["model_hsm_kg"] for r in rr],
                    ls, marker=mk, ms=4, color=f"C{k}", lw=1.2,
                    label=(f"model limit, {label}, CG {z * 1e3:.0f} mm up"
                           if who == "population" else
                           "dashed: the typical model alone" if k == 0 else None))
        for k, x in enumerate(sorted({r["cg_x_m"] for r in pts})):
            rr = sorted((r for r in pts if r["cg_x_m"] == x), key=lambda r: r["hsm_cg_z_m"])
            bx.plot([r["model_hsm_kg"] for r in rr], [r["hsm_cg_z_m"] * 1e3 for r in rr],
                    ls, marker=mk, ms=4, color=f"C{k + 4}", lw=1.2,
                    label=(f"model limit, {label}, CG {x * 1e3:.0f} mm forward"
                           if who == "population" else
                           "dashed: the typical model alone" if k == 0 else None))
    drive = res["drives"][0]["name"]
    ax.set_xlabel("head-supported mass CG forward of the tragion [mm]")
    ax.set_ylabel("head-supported mass allowed [kg]")
    bx.set_xlabel("head-supported mass [kg]")
    bx.set_ylabel("CG above the tragion [mm]")
    top = 1.15 * max([3.0] + [r.get("model_hsm_kg") or 0.0 for who in res["guidance"].values()
                              for r in who["usaarl_longitudinal"]["points"]])
    for a_ in (ax, bx):
        a_.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.13))
        a_.grid(alpha=0.3)
    ax.set_ylim(0, top)
    bx.set_xlim(0, top)
    hsm = res["guidance"]["population"]["usaarl_longitudinal"]["hsm"]
    fig.suptitle(f"The helmet question: the model's neck-only limit (drive {drive}) beside the "
                 f"published guidance; the model's HSM = {hsm}\n(^: at least — the model "
                 f"keeps every neck margin over the whole mass grid there)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return Path(path)
