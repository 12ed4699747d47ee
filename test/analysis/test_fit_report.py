"""`atb-neck fit` and `atb-neck report` end to end on small cases."""

import json
import re
from pathlib import Path

import pytest

from atb_neck_ros import config
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
HIDDEN = ROOT / "test" / "data" / "hidden"


@pytest.mark.readme("atb-neck fit")
def test_fit_recovers_a_mis_set_stiffness(tmp_path):
    """hidden_none is l7_slip exactly: start k1 30 % high, refit it, get the thesis value."""
    cfg = tmp_path / "off.yaml"
    cfg.write_text("atb_neck:\n  ros__parameters:\n    drive_topic: /seat/imu\n    effects:\n"
                   "      slip_joint: {enabled: true, k1: 11383.0, c1: 262.690}\n"
                   "      slip_hardening: {enabled: true, k2: 689476.0}\n")
    out, fit_json = tmp_path / "fitted.yaml", tmp_path / "fit.json"
    p = _cli("fit", HIDDEN / "hidden_none", "--config", cfg, "--params",
             "effects.slip_joint.k1", "-o", out, "--json-out", fit_json)
    assert p.returncode == 0, p.stderr
    m = re.search(r"effects\.slip_joint\.k1 = ([0-9.e+]+) ± ([0-9.e+]+) \(95 %\) N/m", p.stdout)
    assert m
    k1 = config.load(out).spec.effects["slip_joint"]["k1"]
    assert k1 == pytest.approx(8756.34, rel=0.01)
    # FIT.json (what `atb-neck envelope --from-fit` samples): the same value and covariance
    doc = json.loads(fit_json.read_text())
    assert doc["parameters"] == ["effects.slip_joint.k1"] and doc["units"] == ["N/m"]
    assert doc["values"][0] == pytest.approx(k1, rel=1e-9)
    assert doc["covariance"][0][0] > 0
    assert 1.96 * doc["covariance"][0][0] ** 0.5 == pytest.approx(float(m.group(2)), rel=1e-3)


def test_fit_never_writes_a_worse_config(tmp_path, monkeypatch, capsys):
    """A fit that ends worse than the start (forced here) keeps the original and says so."""
    import argparse

    import atb_neck_ros.analysis.identification.fitting as fitting
    from atb_neck_ros.cli import analysis as cli_analysis
    real_fit = fitting.fit

    def worse(*args, **kw):
        f = real_fit(*args, **kw)
        f.rss *= 1e6
        return f
    monkeypatch.setattr(fitting, "fit", worse)
    cfg = tmp_path / "c.yaml"
    cfg.write_text((ROOT / "config" / "l7_slip.yaml").read_text())
    before = cfg.read_text()
    a = argparse.Namespace(bag=str(HIDDEN / "hidden_none"), config=str(cfg), drive="/seat/imu",
                           params=["effects.slip_joint.k1"], output=None)
    assert cli_analysis.cmd_fit(a) == 1
    assert "keeping the original config" in capsys.readouterr().err
    assert cfg.read_text() == before


@pytest.mark.readme("atb-neck report")
def test_report_is_one_self_contained_html(tmp_path):
    out = tmp_path / "r.html"
    p = _cli("report", ROOT / "bags" / "l7_drop_10g", "--config", ROOT / "config/l7_slip.yaml",
             "-o", out)
    assert p.returncode == 0, p.stderr[-2000:]
    html = out.read_text()
    assert html.count("data:image/png;base64,") >= 5           # channels, injury, ranking
    assert "reconstructed from published peak values; not the original recording" in html
    assert "ISO R" in html and "time from impact" in html
    assert "src='http" not in html and 'src="http' not in html   # nothing fetched
