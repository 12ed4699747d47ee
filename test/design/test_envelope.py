"""The helmet design envelope (docs/design.md §9.2): grids, a case against a direct simulate, physics
trends, limits, and the 5th-percentile confidence logic."""

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import norm

from atb_neck_ros import config
from atb_neck_ros.design import envelope as env
from atb_neck_ros.design.sweep import Sweep, run
from atb_neck_ros.errors import UserError
from atb_neck_ros.injury import margins, nij, tolerance_set
from atb_neck_ros.model import G, build, simulate
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
FITTED = ROOT / "config" / "l7_fitted.yaml"


@pytest.fixture(scope="module")
def fitted():
    return config.load(FITTED)


@pytest.fixture(scope="module")
def pulse10():
    return env.pulse_drive(10.0)


def test_grid_syntax():
    assert env.parse_grid("0:3:0.25").tolist() == [0.25 * k for k in range(13)]   # B reached
    assert env.parse_grid("0:1:0.3").tolist() == [0.0, 0.3, 0.6, 0.9]             # B not whole
    assert env.parse_grid("0.05").tolist() == [0.05]
    assert env.parse_grid("-15,0,15").tolist() == [-15.0, 0.0, 15.0]
    assert env.parse_grid("0:0.0508:0.0254").tolist() == [0.0, 0.0254, 0.0508]
    for bad in ("1:0:0.1", "0:1:0", "a", "0:1", "1,1"):
        with pytest.raises(UserError):
            env.parse_grid(bad, "--mass")


def test_pulse_family_is_the_drop(pulse10):
    """1 G seated, 145 ms of free fall, a 10 G (gravity removed) pulse, 1 G after."""
    t, fz = pulse10.t, pulse10.f[:, 2]
    t_impact = env.SEATED + env.FREE_FALL
    assert fz[0] == pytest.approx(G) and fz[-1] == pytest.approx(G)
    ff = (t > env.SEATED + 0.01) & (t < t_impact - 0.001)
    assert np.abs(fz[ff]).max() < 1e-9 and env.FREE_FALL == pytest.approx(0.145)
    assert pulse10.peak_g == pytest.approx(10.0, abs=0.01)


def test_drive_bag_scaled_to_a_peak():
    """--scale: the pulse above 1 G scaled to the asked peak, seated and free fall untouched."""
    bag = ROOT / "bags" / "l7_drop_10g"
    raw, scaled = env.bag_drive(bag, "/seat/imu"), env.bag_drive(bag, "/seat/imu", 12.0)
    assert raw.name == "l7_drop_10g" and scaled.name == "l7_drop_10g_x12G"
    assert scaled.peak_g == pytest.approx(12.0, rel=1e-12)
    low = raw.f[:, 2] <= G
    assert np.array_equal(scaled.f[low, 2], raw.f[low, 2])
    k = 12.0 / raw.peak_g
    assert np.allclose(scaled.f[~low, 2] - G, k * (raw.f[~low, 2] - G), rtol=1e-12)
    assert scaled.dri > raw.dri


def test_a_case_is_a_direct_simulate_of_the_same_config(tmp_path, fitted, pulse10):
    """The envelope's row for one case = simulate on a config file holding the same helmet
    and posture, with the criteria computed here from the docs/design.md §5 formulas."""
    case = env.Case(1.36, 0.0254, 0.01, 10.0, 0)
    spec = fitted.spec.with_effect("helmet_mass", {"dm": 1.36, "dx": 0.0254, "dz": 0.01})
    spec = spec.with_effect("head_pitch", {**spec.effects["head_pitch"],
                                           "theta0": math.radians(10.0)})
    path = tmp_path / "case.yaml"
    config.dump(fitted.with_spec(spec), path)
    direct = simulate(build(config.load(path).spec), pulse10.t, pulse10.f)
    tol = tolerance_set(fitted.tolerance_set)
    n, _ = nij(direct.neck_fz, direct.neck_my, tol)
    axial, _, moment, _ = margins(direct.neck_fx, direct.neck_fz, direct.neck_my, tol)
    expect = {"head_peak_g": np.hypot(direct.head_fx, direct.head_fz).max() / G,
              "nij_peak": n.max(), "margin_axial_N": axial.min(),
              "margin_moment_Nm": moment.min(), "margin_nij": 1.0 - n.max(),
              "max_compression_m": direct.slip.max(),
              "max_head_rotation_deg": np.degrees(np.abs(direct.head_pitch
                                                         - direct.head_pitch[0]).max())}
    base = env.base_spec(fitted.spec)
    serial = env.run_case(env.case_spec(base, case, "head_pitch"), case, pulse10,
                          fitted.tolerance_set)
    # the same case through the process pool, between others
    cases = [env.Case(0.0, 0.0, 0.0, 0.0, 0), case, env.Case(2.0, 0.05, 0.0, -5.0, 0)]
    pooled = run(Sweep(base, cases, [pulse10], "head_pitch", fitted.tolerance_set), jobs=2)[0][1]
    for row in (serial, pooled):
        for k, v in expect.items():
            assert row[k] == pytest.approx(float(v), rel=1e-9, abs=1e-9), k
    assert serial == pooled


def test_more_forward_cg_more_flexion_moment(fitted, pulse10):
    """At the same added mass a helmet CG further forward of the OC loads the upper neck in
    more flexion (its weight × lever arm under the pulse), and more mass compresses more."""
    base = env.base_spec(fitted.spec)

    def row(dm, dx):
        c = env.Case(dm, dx, 0.0, 0.0, 0)
        return env.run_case(env.case_spec(base, c, "head_pitch"), c, pulse10,
                            fitted.tolerance_set)
    flex = [row(2.0, dx)["my_flexion_peak_Nm"] for dx in (-0.05, 0.0, 0.05, 0.10)]
    assert np.all(np.diff(flex) > 0), flex
    axial = [row(dm, 0.0)["margin_axial_N"] for dm in (0.0, 1.0, 2.0, 3.0)]
    assert np.all(np.diff(axial) < 0), axial


def test_limits_from_a_constructed_table():
    """Largest passing mass from the lightest up, the linear crossing of the worst
    utilisation, None when the lightest fails, beyond_grid when all pass, safety factor."""
    def rows(u_nij, u_dri=0.3):
        return [{"drive": "d", "posture_deg": 0.0, "dx_m": 0.0, "dz_m": 0.0, "dm_kg": m,
                 "u_axial": 0.1, "u_moment": 0.1, "u_nij": u, "u_dri": u_dri}
                for m, u in zip((0.0, 1.0, 2.0, 3.0), u_nij)]
    lim, = env.limits(rows([0.4, 0.8, 1.2, 1.6]))
    assert lim["dm_max_grid_kg"] == 1.0 and lim["dm_limit_kg"] == pytest.approx(1.5)
    assert lim["limited_by"] == "nij" and not lim["beyond_grid"]
    lim, = env.limits(rows([0.4, 0.8, 1.2, 1.6]), safety=2.0)      # u ≤ 0.5
    assert lim["dm_max_grid_kg"] == 0.0 and lim["dm_limit_kg"] == pytest.approx(0.25)
    lim, = env.limits(rows([0.4, 0.5, 0.6, 0.7]))
    assert lim["beyond_grid"] and lim["dm_limit_kg"] == 3.0
    lim, = env.limits(rows([0.4, 0.5, 0.6, 0.7], u_dri=1.1))       # seat criterion fails
    assert lim["dm_max_grid_kg"] is None and lim["limited_by"] == "dri"


def test_fifth_percentile_of_a_linear_margin():
    """margin = a + bᵀθ with θ ~ N(μ, Σ): its 5th percentile is a + bᵀμ − 1.645·√(bᵀΣb).
    The sampled estimate must agree within 4 standard errors of a sample quantile,
    √(q(1 − q)/n)·σ/φ(z_q)."""
    mu = np.array([8756.0, 262.7, 27.7])
    A = np.array([[900.0, 0.0, 0.0], [30.0, 20.0, 0.0], [2.0, -1.0, 3.0]])
    cov = A @ A.T
    lo, hi = mu - 50 * np.sqrt(np.diag(cov)), mu + 50 * np.sqrt(np.diag(cov))
    n = 20000
    th = env.sample_params(mu, cov, lo, hi, n, seed=3)
    a, b = 1500.0, np.array([-0.1, 0.8, -12.0])
    q = 0.05
    sd = math.sqrt(b @ cov @ b)
    analytic = a + b @ mu + norm.ppf(q) * sd
    est = env.margin_quantiles((a + th @ b)[:, None], q)[0]
    se = math.sqrt(q * (1 - q) / n) * sd / norm.pdf(norm.ppf(q))
    assert abs(est - analytic) < 4 * se
    assert np.allclose(th.mean(0), mu, atol=4 * np.sqrt(np.diag(cov) / n).max())
    # the same quantile through the per-case confidence row
    rows = [{"margin_axial_N": m, "margin_moment_Nm": 0.0, "margin_nij": 0.0,
             "margin_dri": 0.0, "u_axial": 0.0, "u_moment": 0.0, "u_nij": 0.0, "u_dri": 0.0}
            for m in (a + th @ b)]
    assert env.confidence_row(rows)["margin_axial_N_p05"] == pytest.approx(est)


def test_samples_respect_the_physiological_bounds():
    mu, cov = np.array([0.5, 10.0]), np.diag([0.3 ** 2, 4.0 ** 2])
    lo, hi = np.array([0.0, 0.0]), np.array([1.0, 20.0])
    th = env.sample_params(mu, cov, lo, hi, 500, seed=1)
    assert th.shape == (500, 2) and np.all((th >= lo) & (th <= hi))
    assert np.array_equal(th, env.sample_params(mu, cov, lo, hi, 500, seed=1))   # seeded
    with pytest.raises(UserError, match="outside the physiological bounds"):
        env.sample_params(np.array([5.0, 10.0]), cov, lo, hi, 10, seed=1)


def test_existing_helmet_is_folded_into_the_head(fitted, pulse10):
    """A config's own helmet_mass is the subject's: a zero grid mass reproduces it."""
    own = fitted.spec.with_effect("helmet_mass", {"dm": 0.8, "dx": 0.04, "dz": 0.03})
    direct = simulate(build(own), pulse10.t, pulse10.f)
    c = env.Case(0.0, 0.0, 0.0, 0.0, 0)
    row = env.run_case(env.case_spec(env.base_spec(own), c, "head_pitch"), c, pulse10,
                       fitted.tolerance_set)
    assert row["max_compression_m"] == pytest.approx(direct.slip.max(), rel=1e-12)


@pytest.mark.readme("atb-neck envelope")
def test_envelope_command(tmp_path):
    """The README's command: files, the docs/design.md §9.2 columns exactly, limits, the helmet."""
    out = tmp_path / "envelope"
    p = _cli("envelope", "--config", "config/l7_fitted.yaml", "-o", out, "--mass", "0:3:0.5",
             "--cg-x=-0.05:0.15:0.05", "--pulse", "10", "--pulse", "20", "--pulse", "30",
             "--helmet", "1.2,0.03,0.02", "--safety", "1.5")
    assert p.returncode == 0, p.stderr[-2000:]
    with open(out / "cases.csv") as fh:
        table = list(csv.reader(fh))
    n = len(env.COLUMNS)           # the contract's columns first, in order; then the field's
    assert tuple(table[0][:n]) == env.COLUMNS and len(table) == 1 + 7 * 5 * 3
    assert tuple(table[0][n:]) == env.FIELD_COLUMNS + env.FRAME_COLUMNS
    doc = json.loads((out / "envelope.json").read_text())
    assert len(doc["limits"]) == 3 * 5 and doc["safety_factor"] == 1.5
    assert {lim["drive"] for lim in doc["limits"]} == {"pulse_10G", "pulse_20G", "pulse_30G"}
    for lim in doc["limits"]:       # fewer criteria or a smaller factor never allow less mass
        for strict, loose in (("with_safety", None), ("neck_only_with_safety", "neck_only"),
                              (None, "neck_only")):
            a = (lim[strict] if strict else lim)["dm_limit_kg"]
            b = (lim[loose] if loose else lim)["dm_limit_kg"]
            assert a is None or (b is not None and a <= b + 1e-12)
    assert len(doc["helmet"]["cases"]) == 3 and (out / "envelope.png").stat().st_size > 5000
    # one count throughout: 105 grid + 3 helmet cases are the 108 runs the progress counts
    assert re.search(r"105 grid cases \(.*\) \+ 3 helmet cases = 108 runs", p.stderr), p.stderr
    assert "108/108 runs (100 %)" in p.stderr
    assert "105 grid cases + 3 helmet cases (108 runs)" in p.stdout
    # every helmet verdict names its limiting criterion
    lines = [ln for ln in p.stdout.splitlines() if ln.strip().startswith("helmet ")]
    assert len(lines) == 3 and all(re.search(r"safe \((upper-neck axial force|upper-neck "
                                             r"moment|peak Nij|seat pulse DRI) at [0-9.]+× its "
                                             r"limit\)", ln) for ln in lines), lines


def test_factorial_command(tmp_path):
    """The README's Freivalds & McCauley factorial on the L7 drop (a reconstruction)."""
    out = tmp_path / "factorial"
    p = _cli("envelope", "--config", "config/l7_fitted.yaml", "-o", out, "--mass",
             "0,1.36,2.73", "--cg-x", "0,0.0254,0.0508", "--posture=-15,0,15", "--drive-bag",
             "bags/l7_drop_10g")
    assert p.returncode == 0, p.stderr[-2000:]
    assert "reconstructed from published peak values" in p.stdout
    with open(out / "cases.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 27 and {r["drive"] for r in rows} == {"l7_drop_10g"}
    doc = json.loads((out / "envelope.json").read_text())
    assert doc["posture_joint"] == "head_pitch" and len(doc["upper_neck"]) == 27
    # no added mass, no offset to speak of: the three CG offsets of 0 kg are one case
    for post in ("-15", "0", "15"):
        zero = [tuple(v for k, v in r.items() if k not in ("dx_m", "cg_x_m")) for r in rows
                if r["dm_kg"] == "0" and r["posture_deg"] == post]
        assert len(zero) == 3 and len(set(zero)) == 1


def test_envelope_confidence_from_a_fit_file(tmp_path):
    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps({"parameters": ["effects.head_pitch.S1", "effects.head_pitch.V1"],
                               "values": [27.68, 7.44],
                               "covariance": [[4.0, 0.0], [0.0, 0.25]]}))
    out = tmp_path / "env"
    p = _cli("envelope", "--config", FITTED, "-o", out, "--mass", "0,2", "--cg-x", "0.05",
             "--pulse", "10", "--from-fit", fit, "--samples", "8")
    assert p.returncode == 0, p.stderr[-2000:]
    with open(out / "confidence.csv") as fh:
        conf = list(csv.DictReader(fh))
    with open(out / "cases.csv") as fh:
        nominal = list(csv.DictReader(fh))
    assert len(conf) == 2 and conf[0]["n_samples"] == "8"
    # a low quantile of a margin lies below its nominal value here (a symmetric spread)
    assert float(conf[1]["margin_moment_Nm_p05"]) < float(nominal[1]["margin_moment_Nm"])
    doc = json.loads((out / "envelope.json").read_text())
    assert "p05" in doc["limits"][0] and doc["confidence"]["samples"] == 8


@pytest.mark.parametrize("args, msg", [
    (["--pulse", "10", "--mass", "0:4:1"], "--mass 4 kg is outside"),
    (["--pulse", "10", "--posture=40"], "--posture 40 deg is outside"),
    ([], "give the drives"),
    (["--pulse", "10", "--safety", "0.5"], "safety factor"),
])
def test_envelope_user_errors(tmp_path, capsys, args, msg):
    from atb_neck_ros.cli import main
    assert main(["envelope", "--config", str(FITTED), "-o", str(tmp_path / "o"), *args]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.startswith("atb-neck: error:") and len(err.splitlines()) == 1
