"""The report's section on a record's own frames (analysis/record_frame.py): the ratings of
the four channels a record of a person measures and their curves, measured and model."""

from __future__ import annotations

import html

from . import record_frame
from .figure_html import png_img


def record_frame_figure(t, meas, pred):
    """Four panels, one per record-frame channel: measured and model over the rated window
    (``t`` s from the record's zero)."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(13, 2.8))
    for ax, (name, unit) in zip(axes, record_frame.CHANNELS.items()):
        ax.plot(t * 1e3, meas[name], color="k", lw=1.2, label="measured")
        ax.plot(t * 1e3, pred[name], color="tab:blue", lw=1.2, label="model")
        ax.set_title(f"{name} [{unit}]", fontsize=9)
        ax.set_xlabel("time from the record's zero [ms]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def record_frame_html(r, rf) -> str:
    """The record's own frames (analysis/record_frame.py): the ratings and the four curves."""
    lo, hi = rf["window_ms"]
    rows = "".join(f"<tr><td>{n}</td><td>{html.escape(m['unit'])}</td>"
                   f"<td>{m['iso18571']['overall']:.3f}</td><td>{m['iso18571']['rating']}</td>"
                   f"</tr>" for n, m in rf["channels"].items())
    fig = record_frame_figure(*record_frame.resampled(r, r.cfg.measured_topic))
    return (f"<h2>In the record's frames</h2><p>Head acceleration along the sled axes with "
            f"gravity removed, angular acceleration and rotation from the initial posture, "
            f"{lo:.0f}–{hi:.0f} ms from {html.escape(rf['time_zero'])}, filter "
            f"{html.escape(rf['filter'])}: what a record of a person measures.</p><table><tr>"
            f"<th>channel</th><th>unit</th><th>ISO R</th><th>rating</th></tr>{rows}</table>"
            + png_img(fig))
