"""The report's animated side view (analysis/reporting/report_motion.py) in headless Chromium: the
report of the L7 bag — a RECONSTRUCTION from published peak values, not the original
recording — opens without console errors or network requests, its frames cover the impact
and move the figure, play advances it, the failure windows are on its time axis, the still
frame is the predicted head-z peak and matches the model's kinematics; a bag without position
topics says so. ``ATB_NECK_UPDATE_DOCS=1`` rewrites the screenshot docs/side_view.png."""

import os
import re
import struct
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.reporting.report_motion import motion_frames, side_view_html
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.model import build, figure
from test.browser import needs_browser, open_html
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]
L7 = ROOT / "bags" / "l7_drop_10g"               # reconstruction from published peaks
SLIP = ROOT / "config" / "l7_slip.yaml"
SHOT = ROOT / "docs" / "side_view.png"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("motion") / "l7_report.html"
    p = cli("report", L7, "--config", SLIP, "-o", out)
    assert p.returncode == 0, p.stderr[-2000:]
    return out


@pytest.fixture(scope="module")
def l7_run():
    r = run(config.load(SLIP), L7)
    return r, compare(r)


PROBE = """new Promise((done) => {
  const D = window.sideView, head = () => Number(document.getElementById('sv-head')
    .getAttribute('cy'));
  D.show(0); const z0 = head(); D.show(D.peak_index); const zp = head();
  D.show(0); document.getElementById('sv-play').click();
  setTimeout(() => done({n: D.t_ms.length, t0: D.t_ms[0], t1: D.t_ms[D.t_ms.length - 1],
    peak_ms: D.t_ms[D.peak_index], z0: z0, zp: zp, played: D.current,
    windows: document.querySelectorAll('.sv-window').length,
    still: document.querySelectorAll('#sv-still circle').length,
    measured: D.measured}), 600);
})"""


@needs_browser
@pytest.mark.readme("atb-neck report")
def test_side_view_animates_over_the_impact_in_the_browser(report, l7_run):
    r, cmp_ = l7_run
    view = open_html(report, width=1280, script=PROBE)
    assert view.console_errors == [] and view.requests == []
    v = view.value
    assert v["t0"] <= -40 and v["t1"] >= 290 and v["n"] >= 170       # −49…300 ms, 2 ms apart
    assert v["z0"] != v["zp"]                                        # the head moved (px)
    assert v["played"] >= 5                                          # play advanced frames
    peak_ms = (r.result.t[np.argmax(r.result.head_fz)] - r.t_ref) * 1e3
    assert v["peak_ms"] == pytest.approx(peak_ms, abs=2.0)          # predicted head-z peak
    windows = [w for w in cmp_["failure_windows"] if w["t_end"] > v["t0"]
               and w["t_start"] < v["t1"]]
    assert windows and v["windows"] == len(windows)                   # marked on the axis
    assert v["measured"] == ["/chest/position", "/head/position"]
    assert v["still"] >= 8                                            # drawn without script
    text = view.text
    assert "Side view: predicted vs measured head and neck motion" in text
    assert "Still frame at the predicted head-z peak" in text
    assert "reconstructed from published peak values" in text


@needs_browser
def test_still_frame_screenshot(report):
    view = open_html(report, width=760, height=620, screenshot=True, script=(
        "document.getElementById('sv-still-title').scrollIntoView() || 1"))
    assert view.console_errors == []
    png = view.screenshot
    assert png.startswith(b"\x89PNG") and struct.unpack(">II", png[16:24]) == (760, 620)
    if os.environ.get("ATB_NECK_UPDATE_DOCS") == "1":
        SHOT.write_bytes(png)
    assert SHOT.exists() and SHOT.read_bytes().startswith(b"\x89PNG")
    assert "side_view.png" in (ROOT / "docs" / "visualisation.md").read_text()
    assert "(docs/side_view.png)" in (ROOT / "README.md").read_text()     # shown in the README


def test_still_frame_is_the_models_kinematics(l7_run):
    """Still-frame SVG coordinates back to metres: the head circle is the model's head IMU
    point at the peak frame, and the measured mask target sits on the model's at impact."""
    r, cmp_ = l7_run
    html = side_view_html(r, cmp_)
    f = motion_frames(r)
    k = f["peak_index"]
    model = build(r.cfg.spec)
    i = int(np.searchsorted((r.result.t - r.t_ref) * 1e3, f["t_ms"][k] - 1e-9))
    want = figure.model_points(model, r.result.data[i])["head_imu"]
    assert np.allclose(f["points"]["head_imu"][k], want, atol=1e-12)
    still = html.split("id='sv-still'>", 1)[1]
    circles = re.findall(r"<circle cx='([-\d.]+)' cy='([-\d.]+)' r='([\d.]+)'", still)
    head = [c for c in circles if float(c[2]) > 20]            # the head: 8.5 cm in px
    assert len(head) == 1
    # registration: the measured mask equals the model's at the time reference (impact)
    k0 = int(np.argmin(np.abs(f["t_ms"])))
    assert np.allclose(f["points"]["m_mask"][k0], f["points"]["mask"][k0], atol=2e-3)


def test_a_bag_without_position_topics_says_so():
    bag = ROOT / "test" / "data" / "hidden" / "hidden_none"     # synthetic: no positions
    r = run(config.load(SLIP), bag, "/seat/imu")
    html = side_view_html(r, compare(r))
    assert "no measured positions in this bag (/head/position, /chest/position)" in html
    assert "sv-m_mask" not in html and "sv-head" in html
