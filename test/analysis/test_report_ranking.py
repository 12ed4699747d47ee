"""The report's ΔBIC chart (a PNG, so measured where it is drawn: matplotlib's text boxes
in the rendered figure): no two tick labels or marks overlap, and the caption says once what
is significant."""

import pytest

from atb_neck_ros.analysis import report

CANDIDATES = [("head_pitch", -2267.0), ("seat_coupling", -10.5), ("active_muscle", 3.2),
              ("quadratic_damping", 5896.0)]


def _drawn_ranking(monkeypatch):
    pytest.importorskip("matplotlib")
    seen = []
    monkeypatch.setattr(report, "_png", lambda fig: seen.append(fig) or "")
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
