"""The field's yardsticks in the offline outputs: simulate/compare JSON carry `brinkley`
{dr, beta} and `risk`, equal to injury/ on the same seat record; the report shows them with
their sources. L7 bag: a reconstruction from published peaks, not the recording."""

import json
from pathlib import Path

import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.reporting.report import field_criteria_html
from atb_neck_ros.analysis.evaluation.runs import run, summary
from atb_neck_ros.injury.brinkley import brinkley
from atb_neck_ros.injury.risk import risk_functions
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "l7_drop_10g"


@pytest.fixture(scope="module")
def l7():
    return run(config.load(ROOT / "config" / "l7_fitted.yaml"), BAG)


def test_summary_and_compare_carry_brinkley_and_risk(l7):
    s, c = summary(l7), compare(l7)
    seat = l7.bag.get("/seat/imu")
    ref = brinkley(seat.t, seat.values["lin"])
    for doc in (s, c):
        b = doc["brinkley"]
        assert set(b["dr"]) == {"x", "y", "z"} and set(b["beta"]) == {"low", "moderate", "high"}
        assert b["dr"]["z"] == pytest.approx(s["injury"]["dri"], rel=1e-12)   # z is the DRI
        assert b["beta"] == pytest.approx(ref["beta"])
        assert b["unverified"]                 # the unconfirmed numbers are named
        for name, v in doc["risk"].items():
            assert v["probability"] == pytest.approx(
                risk_functions()[name].probability(s["injury"]["nij_peak"]))
    # L7 (10 G drop): DRI 12.96, so β at the low level = 12.96 / 15.2 on z alone (x, y small)
    assert s["brinkley"]["beta"]["low"] == pytest.approx(12.96 / 15.2, abs=0.005)
    # the README's risks of L7's peak Nij 0.209
    assert [round(s["risk"][k]["probability"] * 100, 1)
            for k in ("nij_ais2", "nij_ais3", "nij_parr2013_ais2")] == [14.1, 5.6, 1.2]


def test_report_section_names_sources(l7):
    h = field_criteria_html(summary(l7))
    assert "Brinkley dynamic response" in h and "unverified" in h
    assert "Eppinger et al. 1999" in h and "Parr" in h and "STANAG 4569" in h


@pytest.mark.readme("atb-neck simulate")
def test_simulate_json_has_brinkley(tmp_path):
    p = cli("simulate", BAG, "--config", "config/l7_fitted.yaml", "-o", tmp_path / "sim",
            "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads(p.stdout)
    assert doc["brinkley"]["beta"]["low"] == pytest.approx(0.8536, abs=1e-3)
    assert doc["risk"]["nij_ais3"]["verified"] is True
