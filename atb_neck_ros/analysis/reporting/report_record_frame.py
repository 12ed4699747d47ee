"""The report's section on a record's own frames (analysis/evaluation/record_frame.py): the ratings
of the four channels a record of a person measures and their curves, measured and model; with a
group's response corridors (analysis/cohort/corridors.py, ``report --corridors``) the band behind
them and how much of each curve lies inside it."""

from __future__ import annotations

import html

import numpy as np

from ..evaluation import record_frame
from .figure_html import png_img


def record_frame_figure(t, meas, pred, corridors=None):
    """Four panels, one per record-frame channel: measured and model over the rated window
    (``t`` s from the record's zero); ``corridors`` {channel: Corridor}: the band behind."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(13, 2.8))
    for ax, (name, unit) in zip(axes, record_frame.CHANNELS.items()):
        if corridors:
            c = corridors[name]
            poly = c.polygon()
            ax.fill(poly[:, 0] * 1e3, poly[:, 1], color="0.85", lw=0,
                    label=f"corridor of {c.n_curves} (ARCGen, ±{c.k_sd:g} SD)")
            ax.plot(c.average[:, 0] * 1e3, c.average[:, 1], color="0.5", lw=0.8, ls="--",
                    label="their characteristic average")
        ax.plot(t * 1e3, meas[name], color="k", lw=1.2, label="measured")
        ax.plot(t * 1e3, pred[name], color="tab:blue", lw=1.2, label="model")
        ax.set_title(f"{name} [{unit}]", fontsize=9)
        ax.set_xlabel("time from the record's zero [ms]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def inside_fractions(t, meas, pred, corridors) -> dict:
    """{channel: (measured, model)}: the share of the samples (t s, the window's) of each
    curve that lie inside the channel's corridor, [1]."""
    return {n: tuple(float(np.mean(c.inside(t, y[n]))) for y in (meas, pred))
            for n, c in corridors.items()}


def record_frame_html(r, rf, corridors=None, facts=None) -> str:
    """The record's own frames (analysis/evaluation/record_frame.py): the ratings and the four
    curves;
    ``corridors`` {channel: Corridor} of a group of records: drawn, and the share of each
    curve inside them (also in ``facts["corridor_inside"]``, when given)."""
    lo, hi = rf["window_ms"]
    t, meas, pred = record_frame.resampled(r, r.cfg.measured_topic)
    share = inside_fractions(t, meas, pred, corridors) if corridors else {}
    if share and facts is not None:
        facts["corridor_inside"] = share
    extra = "<th>measured inside the corridor</th><th>model inside</th>" if share else ""
    rows = "".join(f"<tr><td>{n}</td><td>{html.escape(m['unit'])}</td>"
                   f"<td>{m['iso18571']['overall']:.3f}</td><td>{m['iso18571']['rating']}</td>"
                   + ("".join(f"<td>{v * 100:.0f} %</td>" for v in share[n]) if share else "")
                   + "</tr>" for n, m in rf["channels"].items())
    fig = record_frame_figure(t, meas, pred, corridors)
    note = ""
    if corridors:
        c = next(iter(corridors.values()))
        note = (f"<p class='legend'>Grey band: the response corridor of the {c.n_curves} "
                f"records given to <code>--corridors</code> — ARCGen's arc-length corridor "
                f"(Hartlen &amp; Cronin 2022; the optional arcgen-python package), ±{c.k_sd:g} "
                f"SD about their characteristic average (dashed), over the same window. "
                f"Inside: the share of the window's samples of each curve within the band."
                f"</p>")
    return (f"<h2>In the record's frames</h2><p>Head acceleration along the sled axes with "
            f"gravity removed, angular acceleration and rotation from the initial posture, "
            f"{lo:.0f}–{hi:.0f} ms from {html.escape(rf['time_zero'])}, filter "
            f"{html.escape(rf['filter'])}: what a record of a person measures.</p><table><tr>"
            f"<th>channel</th><th>unit</th><th>ISO R</th><th>rating</th>{extra}</tr>{rows}"
            f"</table>" + png_img(fig) + note)
