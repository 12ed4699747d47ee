"""`atb-neck report` channel plots draw the curves the metrics score: SAE J211 CFC 60 on
measured, predicted and residual, the raw measured samples lighter behind them."""

from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.channels import channels, display
from atb_neck_ros.analysis.evaluation.filters import cfc_filter
from atb_neck_ros.analysis.reporting.report import channel_curves, channel_figure
from atb_neck_ros.analysis.evaluation.runs import run

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def l7():
    return run(config.load(ROOT / "config" / "l7_fitted.yaml"), ROOT / "bags" / "l7_drop_10g")


def _lines(fig):
    return {ln.get_label(): ln for ax in fig.axes for ln in ax.lines}


def test_plotted_lines_are_the_filtered_series(l7):
    curves = channel_curves(l7)
    chs = channels(l7)
    assert set(curves) == set(chs) >= {"head_fx", "head_fz", "head_rate"}
    for name, ch in chs.items():
        lines = _lines(channel_figure(name, curves[name], [], l7.ref_label))
        meas = display(name, cfc_filter(ch.measured, ch.t, 60.0))[0]
        pred = display(name, cfc_filter(ch.predicted, ch.t, 60.0))[0]
        raw = display(name, ch.measured)[0]
        f = "SAE J211 CFC 60"
        assert np.array_equal(lines[f"measured ({f})"].get_ydata(), meas), name
        assert np.array_equal(lines[f"predicted ({f})"].get_ydata(), pred), name
        assert np.allclose(lines[f"residual ({f})"].get_ydata(), pred - meas, atol=1e-9), name
        raw_line = lines["measured, raw"]
        assert np.array_equal(raw_line.get_ydata(), raw) and raw_line.get_alpha() < 1
        assert np.array_equal(lines[f"measured ({f})"].get_xdata(), (ch.t - l7.t_ref) * 1e3)


def test_filtered_residual_drops_the_sensor_noise(l7):
    """What the plot shows is filtered, not raw: CFC 60 (4-pole zero-phase, −3 dB near 100 Hz)
    passes ~103/500 of white-noise power at 1 kHz, so the pre-impact residual's scatter falls
    to ~0.45 of the raw one (< 0.75 leaves the scatter of the estimate over ~55 effectively
    independent samples; unfiltered it would be 1)."""
    for name, c in channel_curves(l7).items():
        pre = c["t_ms"] < -20
        raw = np.std((c["predicted"] - c["measured_raw"])[pre])
        assert np.std(c["residual"][pre]) < 0.75 * raw, name
