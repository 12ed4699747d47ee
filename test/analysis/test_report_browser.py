"""The HTML reports as a user's browser shows them (headless Chromium, test/browser.py): no
console errors, no None/nan/Python reprs in the visible text, nothing wider than a 1280 px
window, the abbreviations explained. Five reports: a lab CSV's record diagnosed and
laddered, the same record without seat x (the missing axis said), the L7 reconstruction on
thesis model (iii) (a pitch rate predicted 0 throughout: no peak to time), a recording's own
report from its predicted topics (`atb-neck simulate` writes them, no DDS needed), and a
real volunteer's (NBDL 1635 with the typical model: the record's own frames)."""

import re
from pathlib import Path

import pytest

from test import atb
from test.browser import needs_browser, open_html
from test.importers.test_import_unmeasured import COLUMNS, write_lab_csv, write_map

ROOT = Path(__file__).resolve().parents[2]
LEAK = re.compile(r"\b(None|nan|NaN|inf)\b|np\.float|\{'|\[np\.")
# what the page lays out: words of table cells broken across lines (a break at a space, a
# dash or a slash is fine), and pairs of SVG texts (tick labels, axis labels) whose boxes meet
LAYOUT = """(() => {
  const broken = [];
  for (const cell of document.querySelectorAll('td, th')) {
    const walk = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);
    for (let n = walk.nextNode(); n; n = walk.nextNode()) {
      for (const m of n.data.matchAll(/[^\\s\\-–—\\/]+/g)) {
        const r = document.createRange();
        r.setStart(n, m.index);
        r.setEnd(n, m.index + m[0].length);
        const lines = new Set([...r.getClientRects()].filter(q => q.width > 0)
                              .map(q => Math.round(q.top)));
        if (lines.size > 1) broken.push(m[0]);
      }
    }
  }
  const overlaps = [];
  for (const svg of document.querySelectorAll('svg')) {
    const t = [...svg.querySelectorAll('text')]
      .filter(e => e.getAttribute('visibility') !== 'hidden')
      .map(e => [e.textContent, e.getBoundingClientRect()]).filter(([, b]) => b.width > 0);
    for (let i = 0; i < t.length; i++) {
      for (let j = i + 1; j < t.length; j++) {
        const a = t[i][1], b = t[j][1];
        if (a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom) {
          overlaps.push([t[i][0], t[j][0]]);
        }
      }
    }
  }
  return {broken, overlaps, texts: document.querySelectorAll('svg text').length};
})()"""


REPORTS = ("ladder", "nox", "l7", "recording", "volunteer")


def _cli(*args):
    p = atb.cli(*args)
    assert p.returncode == 0, p.stderr[-2000:]
    return p


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """The five reports, made once a session for every worker (`test.atb.once`)."""
    return atb.once(tmp_path_factory, "browser_reports", _make_reports)


def _make_reports(d):
    write_lab_csv(d / "lab.csv")
    for name, cols, more in (("ladder", list(COLUMNS), ["--ladder"]),
                             ("nox", [c for c in COLUMNS if c != "seat_x"], [])):
        write_map(d / f"{name}.yaml", cols)
        _cli("import", d / "lab.csv", "--map", d / f"{name}.yaml", "-o", d / name)
        _cli("report", d / name, "--config", ROOT / "config" / "l7_slip.yaml", "--drive",
             "/seat/imu", *more, "-o", d / f"{name}.html")
    _cli("report", ROOT / "bags" / "l7_drop_10g", "--config", ROOT / "config" / "l7_slip.yaml",
         "-o", d / "l7.html")
    _cli("simulate", ROOT / "bags" / "l7_drop_10g", "--config",
         ROOT / "config" / "l7_fitted.yaml", "-o", d / "rec")
    _cli("report", d / "rec", "-o", d / "recording.html")
    _cli("import", ROOT / "data" / "nbdl" / "15g" / "nbdl_15g_1635.csv", "--map",
         ROOT / "config" / "import" / "nbdl.yaml", "-o", d / "volunteer")
    _cli("report", d / "volunteer", "--config", ROOT / "config" / "nbdl_typical.yaml", "-o",
         d / "volunteer.html")
    return {name: d / f"{name}.html" for name in REPORTS}


@needs_browser
@pytest.mark.readme("atb-neck report")
@pytest.mark.parametrize("name", REPORTS)
def test_report_reads_clean_in_a_browser(reports, name):
    view = open_html(reports[name], width=1280)
    assert view.console_errors == []
    assert view.requests == []                         # self-contained
    leaks = [m.group(0) for m in LEAK.finditer(view.text)]
    assert not leaks, f"internals in the visible text: {leaks[:5]}"
    assert view.scroll_width <= 1280, f"{view.scroll_width} px wide at a 1280 px window"
    # the metrics' abbreviations are explained where they are used
    for word in ("ISO/TS 18571: Z corridor", "EP phase", "Sprague & Geers M, P, C"):
        assert word in view.text.replace("\n", " "), word
    text = view.text.replace("\n", " ")
    if name in ("ladder", "nox"):
        assert "ΔBIC: change of the Bayesian information criterion" in text
    if name == "ladder":                                  # fitted values with their σ, units
        assert "verdict: head_pitch (high)" in text
        assert re.search(r"fitted head_pitch: S1 [0-9.]+ ± [0-9.]+ N·m/rad", text), text[-3000:]
    if name == "nox":
        assert "Not in the record: seat x" in text and "verdict: no library effect" in text
    if name == "l7":
        assert "no peak" in view.text                     # head pitch rate predicted 0
    if name == "volunteer":
        assert "In the record's frames" in text and "head_rotation" in text


@needs_browser
@pytest.mark.parametrize("name", REPORTS)
def test_report_at_1400_px_breaks_no_word_and_overlaps_no_label(reports, name):
    """At a 1400 px window: no table cell wraps inside a word ('excelle'/'nt', '1.00'/'0'),
    and no two texts of an SVG (the side view's tick labels and its axis label) overlap."""
    view = open_html(reports[name], width=1400, script=LAYOUT)
    if name != "recording":                             # a recording's report has none
        assert view.value["texts"] > 10                 # the side view was measured
    assert view.value["broken"] == [], f"words broken across lines: {view.value['broken']}"
    assert view.value["overlaps"] == [], f"overlapping labels: {view.value['overlaps']}"
