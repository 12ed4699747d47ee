"""The envelope in designers' frames, with the field's yardsticks and the published guidance:
frame conversion invariance, margin_beta and risk columns against injury/, the risk limit,
and the guidance comparison on a box and a (synthetic, test-only) curve."""

import csv
import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from atb_neck_ros.design import frames, guidance
from atb_neck_ros.design import envelope as env
from atb_neck_ros.injury.brinkley import brinkley
from atb_neck_ros.injury.risk import parse_risk, risk_functions
from atb_neck_ros.errors import UserError
from atb_neck_ros.model.segments import L7
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
README_CMD = ["envelope", "--config", "config/l7_fitted.yaml", "-o", "out/guidance",
              "--cg-frame", "tragion", "--mass", "0:3:0.25", "--cg-x=-0.06:0.04:0.02",
              "--cg-z=-0.02:0.02:0.02", "--pulse", "20", "--pulse", "40", "--risk", "5%",
              "--risk-curve", "nij_parr2013_ais2"]


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


@pytest.mark.readme("atb-neck envelope --config config/l7_fitted.yaml -o out/guidance --cg-frame tragion")
def test_readme_guidance_command(tmp_path):
    out = tmp_path / "guidance"
    cmd = [str(out) if a == "out/guidance" else a for a in README_CMD]
    p = _cli(*cmd)
    assert p.returncode == 0, p.stderr[-2000:]
    rows = _rows(out / "cases.csv")
    doc = json.loads((out / "envelope.json").read_text())
    head = frames.from_head_cg("tragion", 0.0, 0.0)
    assert doc["cg_frame"]["head_cg_in_frame_m"] == pytest.approx(list(head))
    for r in rows:                 # the grid is in the tragion frame; dx, dz from the head CG
        assert r["cg_frame"] == "tragion"
        assert float(r["cg_x_m"]) == pytest.approx(float(r["dx_m"]) + head[0], abs=1e-9)
        assert float(r["cg_z_m"]) == pytest.approx(float(r["dz_m"]) + head[1], abs=1e-9)
    assert sorted({round(float(r["cg_x_m"]), 9) for r in rows}) == [-0.06, -0.04, -0.02, 0.0,
                                                                     0.02, 0.04]
    # margin_beta = 1 - β(low) of the drive's seat (injury.brinkley), risk = P(peak Nij)
    for d in doc["drives"]:
        drive = env.parse_pulse(d["name"].split("_")[1].rstrip("G"))
        beta = brinkley(drive.t, drive.f)["beta"]["low"]
        assert d["brinkley_beta"]["low"] == pytest.approx(beta)
        for r in rows:
            if r["drive"] == d["name"]:
                assert float(r["margin_beta"]) == pytest.approx(1 - beta, rel=1e-8)
    f = risk_functions()["nij_ais3"]
    for r in rows:
        assert float(r["risk_nij_ais3"]) == pytest.approx(f.probability(float(r["nij_peak"])),
                                                          rel=1e-8)
    # the risk limit: the largest grid mass with peak Nij at most the Nij of 5 % risk
    rl = doc["risk"]["limit"]
    parr = risk_functions()["nij_parr2013_ais2"]
    assert rl["nij_at_risk"] == pytest.approx(parr.value_at(0.05))
    assert parr.probability(rl["nij_at_risk"]) == pytest.approx(0.05)
    for lim in doc["limits"]:
        line = sorted((float(r["dm_kg"]), float(r["nij_peak"])) for r in rows
                      if r["drive"] == lim["drive"] and float(r["dx_m"]) == lim["dx_m"]
                      and float(r["dz_m"]) == lim["dz_m"])
        ok = [m for m, n in line if n <= rl["nij_at_risk"]]
        passing = 0
        for m, n in line:                        # the passing run from the lightest mass
            if n > rl["nij_at_risk"]:
                break
            passing += 1
        expect = line[passing - 1][0] if passing else None
        assert lim["at_risk"]["dm_max_grid_kg"] == expect, lim
        assert len(ok) >= passing
    at = {(lim["drive"], round(lim["cg_x_m"], 6), round(lim["cg_z_m"], 6)):
          lim["at_risk"]["dm_limit_kg"] for lim in doc["limits"]}
    assert at[("pulse_20G", 0.0, 0.0)] == pytest.approx(1.28, abs=0.01)     # the README's
    assert at[("pulse_20G", 0.04, 0.0)] == pytest.approx(0.89, abs=0.01)
    # the guidance: USAF box compared, USAARL curves said to be not digitised
    g = doc["guidance"]
    assert g["usaf_fixed_wing"]["frame"] == "oc" and g["usaf_fixed_wing"]["verified"] is False
    usaf = g["usaf_fixed_wing"]
    # the README's figures: 12 HSM CGs in the box, the model looser there by 0.71 kg or more
    assert usaf["compared"] == 12 and usaf["verdict"] == "model looser everywhere compared"
    assert usaf["min_model_minus_guidance_kg"] == pytest.approx(0.71, abs=0.01)
    at40 = [p["model_hsm_kg"] for p in usaf["points"] if p["drive"] == "pulse_40G"
            and p.get("guidance_kg") is not None]
    assert min(at40) == pytest.approx(2.98, abs=0.01) and max(at40) == pytest.approx(3.35,
                                                                                 abs=0.01)
    # the USAARL curves (a third party's digitisation, design/usaarl_hsm.yaml) are compared
    for name in ("usaarl_longitudinal", "usaarl_vertical"):
        assert g[name]["frame"] == "tragion" and "third party" in g[name]["digitising"]
        assert g[name]["compared"] > 0 and g[name]["units"] == "kg (HSM)"
    assert (out / "guidance_oc.png").stat().st_size > 5000


def test_frames_give_the_same_cases(tmp_path):
    """One physical grid given from the head CG and from the condyle: the same cases."""
    x0, z0 = frames.from_head_cg("oc", 0.0, 0.0)
    runs = {}
    for frame, xs, zs in (("head_cg", "0,0.05", "0"), ("oc", f"{x0:.12f},{x0 + 0.05:.12f}",
                                                       f"{z0:.12f}")):
        out = tmp_path / frame
        p = _cli("envelope", "--config", "config/l7_fitted.yaml", "-o", out, "--mass", "0,1",
                 "--cg-x", xs, "--cg-z", zs, "--pulse", "20", "--cg-frame", frame)
        assert p.returncode == 0, p.stderr[-2000:]
        runs[frame] = _rows(out / "cases.csv")
    for a, b in zip(runs["head_cg"], runs["oc"]):
        assert float(a["dx_m"]) == pytest.approx(float(b["dx_m"]), abs=1e-9)
        assert float(a["nij_peak"]) == pytest.approx(float(b["nij_peak"]), rel=1e-9)
        assert float(b["cg_x_m"]) == pytest.approx(float(a["dx_m"]) + x0, abs=1e-9)


def test_bad_frame_and_risk_are_one_line_errors(tmp_path):
    p = _cli("envelope", "--config", "config/l7_fitted.yaml", "-o", tmp_path / "x", "--pulse",
             "10", "--risk", "120%")
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0
    assert "--risk 120%" in p.stderr
    with pytest.raises(UserError):
        frames.check_frame("nose")
    assert parse_risk("5%") == pytest.approx(0.05) and parse_risk("0.1") == 0.1


def test_ais2_curve_has_risk_at_zero_nij():
    """The NHTSA AIS 2+ curve gives 11.4 % at Nij = 0 (a known property of that curve): a 5 %
    risk is met by no Nij, which the envelope says rather than inventing a limit."""
    f = risk_functions()["nij_ais2"]
    assert f.probability(0.0) == pytest.approx(1 / (1 + math.exp(2.054)))
    assert f.value_at(0.05) < 0
    # the Parr 2013 abstract's numbers: 13 % (NHTSA AIS 2+) and 0.91 % (modified) at 0.138
    assert f.probability(0.138) == pytest.approx(0.13, abs=0.005)
    assert risk_functions()["nij_parr2013_ais2"].probability(0.138) == pytest.approx(0.0091,
                                                                                    abs=5e-5)


def _lim(dm, dx, dz, beyond=False):
    v = {"dm_limit_kg": dm, "beyond_grid": beyond, "dm_max_grid_kg": dm, "limited_by": "nij"}
    return {"drive": "d", "posture_deg": 0.0, "dx_m": dx, "dz_m": dz, "neck_only": v}


def test_box_comparison_inside_outside_and_lower_bounds():
    box = guidance.guides()["usaf_fixed_wing"]
    oc = L7.oc_to_head_cg
    # an added mass placed so that the whole HSM's CG is at the box's centre
    hm, (hx, hz) = frames.HELMET_MASK_MASS, frames.helmet_mask_cg_anatomical()
    cx, cz = frames.to_head_cg("oc", 0.5 * sum(box.x_m), 0.5 * sum(box.z_m), oc)
    tx, tz = frames.from_head_cg("tragion", cx, cz, oc)        # target, anatomical
    dm = 1.0
    px, pz = (tx * (hm + dm) - hm * hx) / dm, (tz * (hm + dm) - hm * hz) / dm
    dx, dz = frames.to_head_cg("tragion", px, pz, oc)
    res = guidance.compare(box, [_lim(dm, dx, dz), _lim(dm, 0.10, 0.10)], oc)
    inside, outside = res["points"]
    assert inside["hsm_cg_x_m"] == pytest.approx(0.5 * sum(box.x_m), abs=1e-12)
    assert inside["hsm_cg_z_m"] == pytest.approx(0.5 * sum(box.z_m), abs=1e-12)
    assert inside["model_hsm_kg"] == pytest.approx(hm + dm)
    assert inside["model_minus_guidance_kg"] == pytest.approx(hm + dm - 2.268)
    assert outside.get("outside_box") and outside["guidance_kg"] is None
    assert res["outside_box"] == 1 and res["compared"] == 1
    assert res["verdict"] == "model looser everywhere compared"     # 2.65 kg > 2.27 kg
    # a limit beyond the grid below the guide says nothing (the true limit may be higher)
    small = guidance.compare(box, [_lim(0.1, dx, dz, beyond=True)], oc)
    assert small["verdict"].startswith("no comparison")


def test_curve_comparison_on_a_synthetic_curve():
    """A test-only curve (not a published one): interpolation, stricter/looser signs."""
    curve = replace(guidance.guides()["usaarl_vertical"],
                    points=((0.0, 3.0), (0.10, 1.0)))
    oc = L7.oc_to_head_cg
    res = guidance.compare(curve, [_lim(0.1, 0.0, 0.0), _lim(2.9, 0.0, 0.0)], oc)
    a, b = res["points"]
    assert a["guidance_kg"] == pytest.approx(3.0 - 20.0 * a["hsm_cg_z_m"])
    assert a["model_minus_guidance_kg"] < 0 < b["model_minus_guidance_kg"]
    assert res["verdict"] == "model looser at some CG offsets, stricter at others"
