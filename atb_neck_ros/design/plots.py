"""Envelope figures: peak Nij and axial margin over CG-x × added mass, one column per drive,
with the limit line (every margin ≥ 0, and with the safety factor) and a helmet's design point.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


LINES = ((None, "-", "every margin ≥ 0"), ("with_safety", "--", "every margin, safety {safety:g}"),
         ("neck_only", ":", "neck margins ≥ 0 (no DRI)"),
         ("neck_only_with_safety", "-.", "neck margins, safety {safety:g}"))


def _grid(rows, key):
    dx = sorted({r["dx_m"] for r in rows})
    dm = sorted({r["dm_kg"] for r in rows})
    z = np.full((len(dm), len(dx)), np.nan)
    for r in rows:
        z[dm.index(r["dm_kg"]), dx.index(r["dx_m"])] = r[key]
    return np.array(dx), np.array(dm), z


def _limit_line(lims, drive, posture, dz, which):
    pts = sorted((lim["dx_m"], lim[which]["dm_limit_kg"] if which else lim["dm_limit_kg"])
                 for lim in lims if lim["drive"] == drive and lim["posture_deg"] == posture
                 and lim["dz_m"] == dz)
    x = np.array([p[0] for p in pts])
    y = np.array([np.nan if p[1] is None else p[1] for p in pts], float)
    return x, y


def envelope_figures(rows, lims, out_dir, helmet=None, safety=1.0, drives_doc=()) -> list:
    """One PNG per (posture, dz) slice; returns the paths written ([] if the grid has fewer
    than 2 masses or 2 CG-x values: nothing to contour)."""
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
                dx, dm, z = _grid(sel, key)
                cs = ax.contourf(dx * 100, dm, z, levels=12, cmap="viridis_r" if i == 0
                                 else "viridis")
                fig.colorbar(cs, ax=ax, label=label)
                if np.nanmin(z) < level < np.nanmax(z):
                    ax.contour(dx * 100, dm, z, levels=[level], colors="w", linewidths=1.0,
                               linestyles=":")
                for which, style, lab in LINES:
                    if "safety" in (which or "") and safety == 1.0:
                        continue
                    x, y = _limit_line(lims, drive, posture, dz, which)
                    if np.isfinite(y).any():
                        ax.plot(x * 100, y, "k" + style, lw=1.6,
                                label=lab.format(safety=safety))
                if helmet is not None:
                    ax.plot(helmet[1] * 100, helmet[0], "r*", ms=12,
                            label=f"helmet {helmet[0]:g} kg, dz {helmet[2] * 100:g} cm")
                ax.set_ylim(dm.min(), dm.max())
                if i == 0:
                    dri = next((d["dri"] for d in drives_doc if d["name"] == drive), None)
                    ax.set_title(drive + ("" if dri is None else f" (DRI {dri:.1f})"),
                                 fontsize=9)
                if i == 1:
                    ax.set_xlabel("helmet CG forward of head CG, dx (cm)")
                if j == 0:
                    ax.set_ylabel("added mass (kg)")
        axes[0, 0].legend(fontsize=6, loc="upper right")
        fig.suptitle(f"helmet envelope: posture {posture:g}°, dz {dz * 100:g} cm (black: "
                     "largest safe mass, above it a margin is exceeded; white: Nij = 1, "
                     "axial margin 0)", fontsize=8)
        fig.tight_layout()
        name = "envelope.png" if len(slices) == 1 else \
            f"envelope_posture{posture:g}deg_dz{dz * 100:g}cm.png"
        path = Path(out_dir) / name
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths
