"""The report's ΔBIC chart (a PNG, so measured where it is drawn: matplotlib's text boxes
in the rendered figure): no two tick labels or marks overlap, and the caption says once what
is significant."""

import pytest

from atb_neck_ros.analysis.reporting import report

CANDIDATES = [("head_pitch", -2267.0), ("seat_coupling", -10.5), ("active_muscle", 3.2),
              ("quadratic_damping", 5896.0)]


def _drawn_ranking(monkeypatch):
    pytest.importorskip("matplotlib")
    seen = []
    monkeypatch.setattr(report, "png_img", lambda fig: seen.append(fig) or "")
    d = {"candidates": [{"effect": e, "delta_bic": v} for e, v in CANDIDATES],
         "verdict": {"missing_effect": "head_pitch", "confidence": "high"}}
    report._plot_ranking(d)
    (fig,) = seen
    fig.canvas.draw()
    return fig


def test_the_delta_bic_charts_labels_do_not_overlap(monkeypatch):
    import matplotlib.pyplot as plt
    fig = _drawn_ranking(monkeypatch)
    try:
        ax = fig.axes[0]
        r = fig.canvas.get_renderer()
        labels = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        marks = [t for t in ax.texts if t.get_text().strip().lstrip("−-").isdigit()]
        boxes = [(t.get_text(), t.get_window_extent(r)) for t in labels + marks + [ax.title]]
        for i, (a, ba) in enumerate(boxes):
            for b, bb in boxes[i + 1:]:
                assert not ba.overlaps(bb), f"{a!r} overlaps {b!r}"
        shown = {t.get_text().replace("\u2212", "-") for t in labels + marks}
        assert {"-10", "0"} <= shown                  # the significance line is still named
        assert ax.get_xlabel().count("significant") == 1, ax.get_xlabel()
    finally:
        plt.close(fig)


def test_the_record_frame_figures_texts_do_not_overlap():
    """The volunteer page's four panels (report_record_frame): titles, axis labels and tick
    labels of neighbouring panels never meet, and the legend names both curves."""
    import numpy as np
    import matplotlib.pyplot as plt
    from atb_neck_ros.analysis.evaluation import record_frame
    from atb_neck_ros.analysis.reporting.report_record_frame import record_frame_figure
    t = np.arange(0.05, 0.25, 1e-4)
    curve = {"head_ax_sled": -25 * np.sin(20 * t), "head_az_sled": 15 * np.cos(30 * t),
             "head_alpha": 2000 * np.sin(40 * t), "head_rotation": 90 * np.sin(15 * t) ** 2}
    fig = record_frame_figure(t, curve, {k: 0.9 * v for k, v in curve.items()})
    try:
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        texts = []
        for ax in fig.axes:
            (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
            # tick labels drawn: those whose tick lies inside the axes (matplotlib keeps
            # one beyond each end, not drawn)
            xs = [t_ for t_ in ax.get_xticklabels() if x0 <= t_.get_position()[0] <= x1]
            ys = [t_ for t_ in ax.get_yticklabels() if y0 <= t_.get_position()[1] <= y1]
            items = [ax.title, ax.xaxis.label] + [t_ for t_ in xs + ys if t_.get_text()]
            texts += [(t_.get_text(), t_.get_window_extent(r)) for t_ in items]
        for i, (a, ba) in enumerate(texts):
            for b, bb in texts[i + 1:]:
                assert not ba.overlaps(bb), f"{a!r} overlaps {b!r}"
        labels = [t_.get_text() for t_ in fig.axes[0].get_legend().get_texts()]
        assert labels == ["measured", "model"]
        assert len(fig.axes) == len(record_frame.CHANNELS)
    finally:
        plt.close(fig)


def test_the_record_frame_figure_names_the_corridor_in_its_legend():
    """With a group's corridors every band drawn is in the legend: the corridor and its
    characteristic average beside the two curves."""
    import numpy as np
    import matplotlib.pyplot as plt
    from atb_neck_ros.analysis.evaluation import record_frame
    from atb_neck_ros.analysis.cohort.corridors import Corridor
    from atb_neck_ros.analysis.reporting.report_record_frame import record_frame_figure
    t = np.arange(0.05, 0.25, 1e-3)
    curve = {k: np.sin(20 * t) for k in record_frame.CHANNELS}
    avg = np.c_[t, np.sin(20 * t)]
    band = {k: Corridor(k, u, avg, avg - [0, 0.2], avg + [0, 0.2], 1.0, 7)
            for k, u in record_frame.CHANNELS.items()}
    fig = record_frame_figure(t, curve, curve, band)
    try:
        labels = [t_.get_text() for t_ in fig.axes[0].get_legend().get_texts()]
        assert labels == ["corridor of 7 (ARCGen, ±1 SD)", "their characteristic average",
                          "measured", "model"]
    finally:
        plt.close(fig)
