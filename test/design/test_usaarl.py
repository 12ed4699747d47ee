"""The USAARL head-supported-mass curves (design/usaarl_hsm.yaml, a third party's
digitisation of the published figure) as guides, and the helmet limit against them checked
independently: the limit found by bisection on the model itself against the envelope's grid
crossing, and the curve read straight from the file's points."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import config
from atb_neck_ros.design import envelope as env
from atb_neck_ros.design import frames, guidance
from atb_neck_ros.model.segments import L7

ROOT = Path(__file__).resolve().parents[2]
DATA = yaml.safe_load((ROOT / "atb_neck_ros/design/usaarl_hsm.yaml").read_text())


def test_the_curves_are_the_files_points_and_say_whose():
    g = guidance.guides()
    lon, ver = g["usaarl_longitudinal"], g["usaarl_vertical"]
    np.testing.assert_allclose(np.array(lon.points) * [1e3, 1],
                               DATA["longitudinal"]["points_mm_kg"], rtol=1e-12)
    assert lon.allowed_kg(0.030, 0.0) == pytest.approx(1.81)          # a digitised point
    for gd in (lon, ver):
        assert gd.frame == "tragion" and not gd.verified
        assert "third party" in gd.digitising and "not the primary report" in gd.source


def test_the_vertical_curve_turned_into_the_mass_allowed_at_a_height():
    """m(z) = max{m: z_max(m) >= z}: on the falling part z_max(m(z)) = z (the file's curve,
    mass -> highest CG, interpolated directly); its flat part ends at 1.75 kg, 52 mm."""
    pts = np.array(DATA["vertical"]["points_kg_mm"], float)
    ver = guidance.guides()["usaarl_vertical"]
    falling = pts[1:]                                   # from the flat's end to 2.5 kg, 0 mm
    for z_mm in (0.0, 10.0, 30.0, 41.0, 51.9):
        m = ver.allowed_kg(0.0, z_mm * 1e-3)
        assert np.interp(m, falling[:, 0], falling[:, 1]) == pytest.approx(z_mm, abs=1e-9)
    assert ver.allowed_kg(0.0, 0.052) == pytest.approx(1.75)
    assert ver.allowed_kg(0.0, 0.060) is None and ver.allowed_kg(0.0, -0.001) is None


def test_a_volunteer_head_carries_no_helmet_of_its_own():
    nbdl = config.load(ROOT / "config/nbdl_typical.yaml").spec.segments
    assert guidance.carries_l7_helmet(L7) and not guidance.carries_l7_helmet(nbdl)
    m, cg = guidance.model_hsm(1.2, 0.03, 0.01, nbdl.oc_to_head_cg, l7_helmet=False)
    assert m == 1.2
    assert cg == pytest.approx(frames.from_head_cg("tragion", 0.03, 0.01, nbdl.oc_to_head_cg))


def _worst_neck(cfg, base, dm, dx, dz, drive):
    case = env.Case(dm, dx, dz, 0.0, 0)
    row = env.run_case(env.case_spec(base, case, None), case, drive, cfg.tolerance_set)
    return max(row[f"u_{c}"] for c in env.NECK)


def test_limit_by_bisection_against_the_envelope_and_the_curve(tmp_path):
    """L7 at 30 G, the added mass 10 cm forward of its head CG: the neck-only limit by
    bisection of the worst neck utilisation (to 1 g) against the envelope's linear crossing
    on its 0.25 kg grid, and envelope.json's USAARL longitudinal difference against the
    HSM (L7's helmet + mask + that mass, their CG by moments) and the file's curve."""
    cfg = config.load(ROOT / "config/l7_fitted.yaml")
    base = env.base_spec(cfg.spec)
    drive = env.pulse_drive(30.0)
    dx = 0.10
    lo, hi = 0.0, 3.0
    assert _worst_neck(cfg, base, lo, dx, 0.0, drive) < 1 < _worst_neck(cfg, base, hi, dx, 0.0,
                                                                          drive)
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _worst_neck(cfg, base, mid, dx, 0.0, drive) <= 1 else (lo, mid)
    out = tmp_path / "env"
    p = subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", "envelope", "--config",
                        "config/l7_fitted.yaml", "-o", str(out), "--mass", "0:3:0.25",
                        "--cg-x", str(dx), "--pulse", "30"], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads((out / "envelope.json").read_text())
    [lim] = doc["limits"]
    got = lim["neck_only"]["dm_limit_kg"]
    # the grid's linear crossing vs the bisected root: within the curvature of the worst
    # utilisation over one 0.25 kg cell (a few percent of it)
    assert got == pytest.approx(lo, abs=0.02)
    [pt] = doc["guidance"]["usaarl_longitudinal"]["points"]
    hm, (hx, _) = frames.HELMET_MASK_MASS, frames.helmet_mask_cg_anatomical()
    px = frames.from_head_cg("tragion", dx, 0.0)[0]
    x = (hm * hx + got * px) / (hm + got)                       # the HSM's CG, by moments
    lon = np.array(DATA["longitudinal"]["points_mm_kg"], float)
    allowed = np.interp(x * 1e3, lon[:, 0], lon[:, 1])
    assert pt["hsm_cg_x_m"] == pytest.approx(x, abs=1e-9)
    assert pt["model_minus_guidance_kg"] == pytest.approx(hm + got - allowed, abs=1e-9)
    where = doc["guidance"]["usaarl_longitudinal"]["where"]
    word = "above" if hm + got > allowed else "below"
    assert where.startswith(f"{word} the guide at 1 of 1 CG points, by "
                            f"{hm + got - allowed:+.2f}")
