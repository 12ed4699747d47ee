"""docs/population.md run as written (every command of its walk-through, in a temporary
directory) and every number it quotes checked against what the commands wrote; plus the
population command's one-line errors, --json, and the population envelope's rule."""

import json
import math
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from atb_neck_ros.design import population_envelope as penv
from test import atb as shared, docs

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "population.md"
LBF_IN = 175.126835                       # N/m per lbf/in
LBF_IN2 = 6894.757                        # N/m² per lbf/in²


def doc_commands():
    blocks = re.findall(r"```sh\n(.*?)```", DOC.read_text(), re.S)
    return [ln.strip() for b in blocks for ln in b.splitlines() if ln.strip().startswith("atb-neck ")]


def atb(args, cwd, timeout=900):
    """A real process: the walk-through as typed, and the commands whose work runs on pools."""
    return subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """The walk-through run once a session (`test.atb.once`), in a copy of its own for the
    tests of this worker (they write beside it)."""
    runs = shared.once(tmp_path_factory, "population_doc", _walk)
    return shared.private_copy(tmp_path_factory, "population_doc"), runs


def _walk(d):
    for sub in ("config", "bags"):
        (d / sub).symlink_to(ROOT / sub)
    runs = []
    for c in doc_commands():
        p = atb(shlex.split(c)[1:], d)
        assert p.returncode == 0, (c, p.stderr[-3000:])
        runs.append((c, p))
    return runs


def _pop(d, name="population"):
    return json.loads((d / "out" / name / "population.json").read_text())


@pytest.mark.readme("atb-neck population", "atb-neck make-bags --cohort", "atb-neck simulate",
                    "atb-neck envelope")
def test_walkthrough_runs_as_written(walk):
    d, runs = walk
    assert [shlex.split(c)[1] for c, _ in runs] == ["make-bags", "population", "simulate",
                                                    "envelope", "population"]
    out = d / "out" / "population"
    for f in ("population.json", "subjects.csv", "typical.yaml", "population_estimates.png",
              "population_peaks.png"):
        assert (out / f).is_file(), f
    pop_stdout, pop_stderr = runs[1][1].stdout, runs[1][1].stderr
    assert pop_stdout.startswith("SYNTHETIC cohort")
    assert "stage 1, per-record fits: 27 runs" in pop_stderr and "ETA" in pop_stderr
    assert "N/m" in pop_stdout and "N·s/m" in pop_stdout and " G" in pop_stdout
    assert "SYNTHETIC" in (out / "typical.yaml").read_text().splitlines()[0]


def test_population_json_has_the_contract_fields(walk):
    d, _ = walk
    doc = _pop(d)
    assert doc["n_subjects"] == 9 and doc["n_records"] == 27 and doc["synthetic"] is True
    assert "Paule-Mandel" in doc["method"]
    for key, p in doc["parameters"].items():
        assert {"unit", "mean", "mean_ci95", "sd", "sd_ci95"} <= set(p)
        assert p["mean_ci95"][0] < p["mean"] < p["mean_ci95"][1]
        assert p["sd_ci95"][0] <= p["sd"] <= p["sd_ci95"][1]
    s1 = doc["subjects"]["C01"]["effects.slip_joint.k1"]
    assert s1["unit"] == "N/m" and s1["sigma"] > 0
    assert set(doc["loso"]["summary"]) == {"loso", "own", "l7"}
    assert doc["correlation"]["effects.slip_joint.k1"]["effects.slip_hardening.k2"]["r"] is not None


def test_cohort_truth_is_covered(walk):
    """The cohort's drawing distribution (test-only sidecar): the 95 % intervals of the means
    and of the between-subject SDs cover the true medians and SDs of ln."""
    d, _ = walk
    doc = _pop(d)
    truth = yaml.safe_load((d / "out" / "cohort" / "truth.yaml").read_text())["population"]
    for key, t in truth.items():
        p = doc["parameters"][key]
        assert p["mean_ci95"][0] <= t["median"] <= p["mean_ci95"][1], key
        s = math.sqrt(math.log(1 + t["cv"] ** 2))
        assert p["sd_ci95"][0] <= s <= p["sd_ci95"][1], key


def _rows(table_head):
    """The data rows of the table whose header starts with ``table_head``."""
    out = []
    for ln in DOC.read_text().split(table_head, 1)[1].splitlines()[1:]:
        if not ln.startswith("|"):
            break
        if ln.startswith("| "):
            out.append(ln)
    return out


def test_doc_numbers_are_what_the_commands_wrote(walk):
    d, _ = walk
    doc = _pop(d)
    truth = yaml.safe_load((d / "out" / "cohort" / "truth.yaml").read_text())["population"]
    rows = [r for r in _rows("| parameter | unit |") if r.startswith("| `")]
    assert len(rows) == len(doc["parameters"])
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        key = cells[0].strip("`")
        p = doc["parameters"][key]
        assert cells[1] == p["unit"]
        assert cells[2] == f"{p['mean']:.4g} [{p['mean_ci95'][0]:.4g}, {p['mean_ci95'][1]:.4g}]"
        assert cells[3] == f"{p['sd']:.3f} [{p['sd_ci95'][0]:.3f}, {p['sd_ci95'][1]:.3f}]"
        assert cells[4] == f"{truth[key]['median']:.4g}"
        assert cells[5] == f"{math.sqrt(math.log(1 + truth[key]['cv'] ** 2)):.3f}"
        assert p["covariate"] is None          # the doc says none is kept
    par = doc["parameters"]
    text = DOC.read_text()
    assert f"k1 ≈ {par['effects.slip_joint.k1']['mean'] / LBF_IN:.1f} lbf/in" in text
    assert f"k2 ≈ {par['effects.slip_hardening.k2']['mean'] / LBF_IN2:.0f} lbf/in²" in text
    assert f"c1 ≈ {par['effects.slip_joint.c1']['mean'] / LBF_IN:.2f} lbf·s/in" in text
    birge = [v["birge_ratio"] for v in doc["subjects"].values()]
    flat = " ".join(text.split())
    assert f"Birge ratios {min(birge):.0f}–{max(birge):.0f}" in flat
    assert f"understate the error {math.sqrt(min(birge)):.0f}–{math.sqrt(max(birge)):.0f}-fold" \
        in flat
    s = doc["loso"]["summary"]
    loso_rows = _rows("| model | RMS error |")[:3]
    for row, m, digits in zip(loso_rows, ("loso", "own", "l7"), (2, 3, 2)):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[1] == f"{s[m]['head_fz_rms_G_median']:.{digits}f} G", m
        pk_digits = 3 if m == "own" else 2
        assert cells[2] == f"{s[m]['head_fz_peak_abs_error_G_median']:.{pk_digits}f} G", m
    # the population predicts a new subject better than L7's model, worse than its own fit
    assert s["own"]["head_fz_rms_G_median"] < s["loso"]["head_fz_rms_G_median"] < \
        s["l7"]["head_fz_rms_G_median"]
    assert "twice as well" in text and \
        s["l7"]["head_fz_rms_G_median"] / s["loso"]["head_fz_rms_G_median"] > 1.7


def test_readme_summary_is_what_the_commands_wrote(walk):
    """The README's "typical aircrew" paragraph carries the same figures as the run."""
    d, _ = walk
    par = _pop(d)["parameters"]
    text = " ".join(docs.section("Typical aircrew (a SYNTHETIC cohort) and the moving figure")
                    .split())
    for key, name, unit in (("effects.slip_joint.k1", "k1", "N/m"),
                            ("effects.slip_hardening.k2", "k2", "N/m²"),
                            ("effects.slip_joint.c1", "c1", "N·s/m")):
        p = par[key]
        assert f"{name} {p['mean']:.4g} {unit} [{p['mean_ci95'][0]:.4g}, " \
               f"{p['mean_ci95'][1]:.4g}]" in text, name
    sds = ", ".join(f"{par[k]['sd']:.3f}" for k in ("effects.slip_joint.k1",
                    "effects.slip_hardening.k2", "effects.slip_joint.c1"))
    assert f"between-subject SD of ln {sds}" in text
    env = json.loads((d / "out" / "population_envelope" / "population_envelope.json")
                     .read_text())
    line = next(ln for ln in env["limits"] if ln["criteria"] == "neck_only"
                and ln["dx_m"] == 0.0508)
    assert f"up to {line['population']['dm_limit_kg']:.2f} kg added" in text
    assert line["l7_only"]["beyond_grid"] and "L7 alone passes the whole 3 kg grid" in text
    assert "SYNTHETIC" in text and "docs/side_view.png" in text


def test_doc_envelope_limits_are_what_the_command_wrote(walk):
    d, runs = walk
    env = json.loads((d / "out" / "population_envelope" / "population_envelope.json")
                     .read_text())
    assert env["synthetic"] and env["subjects_drawn"] == 100 and env["fraction"] == 0.95
    neck = {ln["dx_m"]: ln for ln in env["limits"] if ln["criteria"] == "neck_only"}
    every = [ln for ln in env["limits"] if ln["criteria"] == "every_margin"]
    assert all(ln["l7_only"]["limited_by"] == "dri" for ln in every)    # "exceeds the DRI"

    def fmt(v):
        return f"{'≥ ' if v['beyond_grid'] else ''}{v['dm_limit_kg']:.2f} kg"
    pop_row, l7_row = _rows("| limit (neck margins) |")[:2]
    assert pop_row == f"| 95 % of the population | {fmt(neck[0.0]['population'])} | " \
                      f"{fmt(neck[0.0508]['population'])} |"
    assert l7_row == f"| L7 only | {fmt(neck[0.0]['l7_only'])} | {fmt(neck[0.0508]['l7_only'])} |"
    low = neck[0.0508]["population"]["subject_limits_kg"]["min"]
    assert f"the lowest drawn subject {low:.2f} kg" in DOC.read_text()
    assert "SYNTHETIC" in runs[3][1].stdout and "L7 only" in runs[3][1].stdout


def test_typical_yaml_is_accepted_by_the_commands(walk):
    d, runs = walk
    sim = json.loads(runs[2][1].stdout)
    assert sim["config"].endswith("typical.yaml") and (d / "out" / "typical_C01").exists()
    p = shared.cli("compare", "out/cohort/bags/C01_h0", "--config",
                   "out/population/typical.yaml", "--json", cwd=d)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["channels"]["head_fz"]["rms"] < 10.0      # m/s²
    from atb_neck_ros import config
    cfg = config.load(d / "out" / "population" / "typical.yaml")
    pop = _pop(d)
    assert cfg.spec.effects["slip_joint"]["k1"] == pytest.approx(
        pop["parameters"]["effects.slip_joint.k1"]["mean"], rel=1e-12)


def test_dask_gives_the_same_population(walk):
    d, _ = walk
    a, b = _pop(d), _pop(d, "population_dask")
    assert a["parameters"] == b["parameters"] and a["subjects"] == b["subjects"]
    assert a["loso"] == b["loso"]


def test_json_prints_one_object_and_reuses_the_cache(walk):
    d, _ = walk
    p = atb(["population", "--subjects", "out/cohort/subjects.yaml", "--config",
             "config/l7_fitted.yaml", "-o", "out/population", "--json"], d)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert doc["parameters"] == _pop(d)["parameters"]
    assert "27 from cache" in p.stderr


@pytest.mark.parametrize("args, msg", [
    (["--subjects", "nope.yaml"], "no such file"),
    (["--subjects", "out/cohort/subjects.yaml", "--params", "effects.slip_joint.k9"],
     "has no parameter"),
    (["--subjects", "out/cohort/subjects.yaml", "--params", "effects.neck_pitch.S1"],
     "not a parameter of an enabled effect"),
    (["--subjects", "two.yaml"], "a population needs at least 3"),
])
def test_bad_input_is_one_line(walk, args, msg):
    d, _ = walk
    two = yaml.safe_load((d / "out" / "cohort" / "subjects.yaml").read_text())
    two["subjects"] = two["subjects"][:2]
    two["records"] = [r for r in two["records"] if r["subject"] in ("C01", "C02")]
    (d / "out" / "cohort" / "two.yaml").write_text(yaml.safe_dump(two))
    args = [a.replace("two.yaml", "out/cohort/two.yaml") for a in args]
    p = shared.cli("population", *args, "--config", "config/l7_fitted.yaml", "-o",
                   "out/pop_err", cwd=d)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert lines[-1].startswith("atb-neck: error:") and msg in lines[-1], p.stderr
    assert "Traceback" not in p.stderr


def test_envelope_population_bad_input_is_one_line(tmp_path):
    (tmp_path / "bad.json").write_text("{}")
    p = shared.cli("envelope", "--population", tmp_path / "bad.json", "-o", tmp_path / "e",
                   cwd=tmp_path)
    assert p.returncode == 2 and "give --config" in p.stderr and "Traceback" not in p.stderr
    p = shared.cli("envelope", "--population", tmp_path / "bad.json", "--config",
                   ROOT / "config" / "l7_fitted.yaml", "-o", tmp_path / "e", cwd=tmp_path)
    assert p.returncode == 2 and "not a population file" in p.stderr


def test_population_limit_is_the_lower_quantile_of_subject_limits():
    """Independent of the sweep: 20 subjects with limits 1..20 kg; 19 of 20 (95 %) keep
    every margin up to 2 kg, 10 of 20 up to 11 kg; two subjects failing at the lightest
    mass leave no mass that 95 % keep."""
    lims = [{"dm_limit_kg": float(k), "beyond_grid": False, "dm_max_grid_kg": float(k),
             "limited_by": "nij"} for k in range(1, 21)]
    assert penv.population_limit(lims, 0.95)["dm_limit_kg"] == 2.0
    assert penv.population_limit(lims, 0.5)["dm_limit_kg"] == 11.0
    none = {"dm_limit_kg": None, "beyond_grid": False, "dm_max_grid_kg": None,
            "limited_by": "nij"}
    lims[0] = none
    assert penv.population_limit(lims, 0.95)["dm_limit_kg"] == 2.0
    lims[1] = none
    r = penv.population_limit(lims, 0.95)
    assert r["dm_limit_kg"] is None and r["failing_lightest"] == 2
    every = [{"dm_limit_kg": 3.0, "beyond_grid": True, "dm_max_grid_kg": 3.0,
              "limited_by": None}] * 20
    r = penv.population_limit(every, 0.95)
    assert r["beyond_grid"] and r["dm_limit_kg"] == 3.0


def test_drawn_subjects_follow_the_population():
    """Subjects drawn from a population file have its geometric means and SDs of ln."""
    import numpy as np
    mean = np.log([8000.0, 250.0])
    cov = np.diag([0.2, 0.1]) ** 2
    pm = penv.PopulationModel(("effects.slip_joint.k1", "effects.slip_joint.c1"), mean, cov,
                              {}, {}, np.log([1.77, 78.0]), np.diag([0.035, 0.12]) ** 2,
                              True, None)
    subs = penv.draw_subjects(pm, 2000, seed=3)
    k1 = np.log([s[1]["slip_joint"]["k1"] for s in subs])
    h = np.log([s[0]["height_m"] for s in subs])
    assert k1.mean() == pytest.approx(mean[0], abs=0.02) and k1.std() == pytest.approx(0.2, rel=0.08)
    assert h.mean() == pytest.approx(np.log(1.77), abs=0.005)


@pytest.mark.readme("atb-neck batch")
def test_doc_why_seat_coupling_is_fitted(walk):
    """The doc's numbers for k1, k2, c1 fitted with ω, ζ held at L7's (a batch fit) against
    the population's own fits with them."""
    d, _ = walk
    p = atb(["batch", "fit", "out/cohort/subjects.yaml", "-o", "out/fit3", "--config",
             "config/l7_fitted.yaml", "--params", *[k for k in
             ("effects.slip_joint.k1", "effects.slip_hardening.k2", "effects.slip_joint.c1")]], d)
    assert p.returncode == 0, p.stderr[-2000:]
    three = [json.loads(f.read_text())["result"] for f in
             sorted((d / "out" / "fit3" / "records").glob("*.json"))]
    five = [json.loads(f.read_text())["result"] for f in
            sorted((d / "out" / "population" / "fits" / "records").glob("*.json"))]
    assert len(three) == len(five) == 27
    on_bound = sum(r["parameters"]["effects.slip_joint.k1"]["on_bound"] for r in three)
    rms3 = [r["residual_rms_over_noise"] for r in three]
    rms5 = [r["residual_rms_over_noise"] for r in five]
    text = " ".join(DOC.read_text().split())
    assert (f"1000 N/m lower bound in {on_bound} of the 27 records and the whitened residual "
            f"RMS is {min(rms3):.1f}–{max(rms3):.1f}; with ω, ζ fitted it is "
            f"{min(rms5):.2f}–{max(rms5):.2f}") in text


def test_envelope_population_json_is_one_object(walk):
    d, _ = walk
    p = atb(["envelope", "--population", "out/population/population.json", "-o",
             "out/penv_json", "--pulse", "16", "--cg-x", "0.0508", "--mass", "2:3:0.5",
             "--population-subjects", "10", "--fraction", "0.9", "--json"], d)
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads(p.stdout)
    assert doc["fraction"] == 0.9 and doc["subjects_drawn"] == 10 and doc["synthetic"]
    assert {ln["criteria"] for ln in doc["limits"]} == {"every_margin", "neck_only"}
    assert "envelope --population" in p.stderr                 # progress on stderr
