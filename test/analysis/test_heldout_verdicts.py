"""Verdicts on bags we did not make: an independent implementation of docs/design.md §4
(heldout.py), noise on every sensor with the drive's σ varied independently of the head's (0 to
2×).

- each hidden library effect -> that effect, ``high``, its fitted values near the truth;
- no hidden effect -> ``none``;
- weak physics outside the library (a head-IMU mount resonance with a baseline residual ~1.5-2×
  the noise floor; a clock offset of 1-5 ms between seat and head IMUs) -> never ``high``.

The grid is `--heldout-grid quick` (pytest's option; default: every effect once, every
drive/head noise ratio used twice, a few minutes) or `full` (every effect at every ratio, two
seeds each). Seeds are fixed. Only the assertions read the truths.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from atb_neck_ros import config
from atb_neck_ros.analysis.identification.diagnosis import diagnose
from atb_neck_ros.analysis.evaluation.runs import run

from test import atb as shared

from . import heldout

ROOT = Path(__file__).resolve().parents[2]
L7_SLIP = ROOT / "config" / "l7_slip.yaml"
GRID = shared.OPTIONS["heldout_grid"]          # ./scripts/test --heldout-grid full
CASES = {c[0]: c for c in heldout.CASES}
LIBRARY = [c[0] for c in heldout.CASES if c[1]]

if GRID == "full":
    EFFECT_RUNS = [(n, ratio, seed) for n in LIBRARY for ratio in (0.0, 0.5, 1.0, 2.0)
                   for seed in (1, 2)]
    NONE_RUNS = [("none", ratio, seed) for ratio in (0.0, 1.0, 2.0) for seed in (1, 2)]
    MOUNTS = [(w, z, ratio, seed) for w in (200.0, 250.0, 300.0, 350.0, 400.0)
              for z in (0.1, 0.3, 0.7) for ratio, seed in ((1.0, 5), (2.0, 6), (0.5, 7))]
    CLOCKS = [(c, ratio, seed) for c in (1e-3, 2e-3, 3e-3, 4e-3, 5e-3)
              for ratio, seed in ((1.0, 5), (2.0, 6), (0.5, 7))]
else:   # every effect once (muscle twice); drive/head σ ratios 0, 1, 2 each two or three times
    EFFECT_RUNS = [("muscle", 2.0, 1), ("muscle", 0.0, 1), ("seat", 1.0, 1), ("helmet", 2.0, 1),
                   ("qdamp", 0.0, 1), ("neck", 1.0, 1), ("head", 0.0, 1)]
    NONE_RUNS = [("none", 2.0, 1)]
    # the mounts a muscle fit had absorbed to the noise floor (named `high` before the
    # measurement rivals of `analysis.identification.alternatives`), and two of the earlier cases
    MOUNTS = [(250.0, 0.3, 1.0, 5), (350.0, 0.1, 1.0, 5), (400.0, 0.1, 1.0, 5),
              (300.0, 0.1, 2.0, 6), (200.0, 0.3, 2.0, 6)]
    CLOCKS = [(1e-3, 1.0, 5), (5e-3, 1.0, 5), (2e-3, 2.0, 6)]
# (kind, mount (ω rad/s, ζ), clock offset s, drive/head σ ratio, seed)
OUTSIDE = [("mount", (w, z), None, ratio, seed) for w, z, ratio, seed in MOUNTS] + \
    [("clock", None, c, ratio, seed) for c, ratio, seed in CLOCKS]
# Fitted values are checked record by record with a clean drive. With a noisy drive they are
# checked over independent drive-noise draws (the 8-seed test below), not record by record:
# the records of one seed share one draw, and seed 1's is a tail draw (beyond all 200 Monte
# Carlo draws of its own distribution on head z) that moves seat ζ, muscle τ and C_m together;
# here the verdict is asserted and the z-scores are printed.
STRICT = [r for r in EFFECT_RUNS if r[1] == 0.0]
N_CHECKS = sum(len(CASES[n][2]) for n, _, _ in STRICT)
# family-wise 1 % over every parameter checked: a correct fit lands within Z_MAX σ of truth
Z_MAX = float(stats.norm.ppf(1 - 0.01 / (2 * max(N_CHECKS, 1))))


def _cfg():
    return replace(config.load(L7_SLIP), drive_topic="/seat/imu")


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("heldout")
    made = {}

    def make(key, effect, params, pulse, ratio, seed, mount=None, clock=0.0):
        if key not in made:
            path = root / "_".join(map(str, key)).replace(" ", "")
            made[key] = (path, heldout.make_bag(path, effect, params, pulse,
                                                ratio * heldout.HEAD_SIGMA, seed=seed,
                                                mount_wz=mount, clock_offset=clock))
        return made[key]
    make.once = lambda name, build: shared.once(tmp_path_factory, name, build)
    return make


_DIAGNOSES = {}


def _diagnose(bags, key, *args, **kw):
    if key not in _DIAGNOSES:
        def build(_):       # once a session for every worker (test.atb.once)
            path, truth = bags(key, *args, **kw)
            return diagnose(run(_cfg(), path), progress=lambda m: None), truth
        _DIAGNOSES[key] = d, truth = bags.once(f"heldout_{shared.key(key)}", build)
        v, best = d["verdict"], d["candidates"][0]
        print(f"{key}: baseline {d['baseline_rms_over_noise']:.2f}× floor -> "
              f"{v['missing_effect']} {v['confidence']}; best {best['effect']} ΔBIC "
              f"{best['delta_bic']:.0f} (white {best['delta_bic_white']:.0f}); "
              f"{v.get('reason', '')}")     # shown by pytest -rA: the numbers in the README
    return _DIAGNOSES[key]


def _z_scores(d, truth):
    """(param, z) of the named effect's fitted values against the truth, with the sandwich σ
    of the diagnosis. Parameters the record cannot determine are left out: with the pitch
    joints locked a head-borne mass's offset dx, dz changes nothing (σ → ∞ there)."""
    cand = next(c for c in d["candidates"] if c["effect"] == truth["effect"])
    f = d.fits[truth["effect"]]
    cols = {p.name: np.linalg.norm(f.jac[:, i]) for i, (n, p) in enumerate(f.free)}
    out = []
    for k, v in truth["params"].items():
        if k not in cand["uncertainty"] or cols.get(k, 0.0) < 1e-9:
            continue
        out.append((k, (cand["params"][k] - v) / cand["uncertainty"][k]))
    return out


@pytest.mark.parametrize("name,ratio,seed", EFFECT_RUNS)
def test_hidden_library_effect_is_named_high(bags, name, ratio, seed):
    _, effect, params, pulse = CASES[name]
    d, truth = _diagnose(bags, (name, ratio, seed), effect, params, pulse, ratio, seed)
    v = d["verdict"]
    assert v["missing_effect"] == truth["effect"], v
    assert v["confidence"] == "high", v
    assert set(d) >= {"noise", "residual_noise", "candidates", "verdict"}
    z = _z_scores(d, truth)
    print(f"{name} drive/head σ {ratio}: " + ", ".join(
        f"{k} {d['candidates'][0]['params'][k]:.5g} (truth {truth['params'][k]:.5g}, "
        f"{zi:+.1f}σ)" for k, zi in z))
    assert z
    if ratio == 0.0:
        assert all(abs(zi) <= Z_MAX for _, zi in z), (z, Z_MAX)


def test_fitted_values_within_2_sigma_as_often_as_a_correct_fit_should(bags):
    """Across the clean-drive records, |fit − truth| ≤ 2σ for at least the binomial 1 %
    quantile of the checks at P(|z| ≤ 2) = 95.4 % — what honest σ give; too-small σ fail."""
    z = []
    for name, ratio, seed in STRICT:
        _, effect, params, pulse = CASES[name]
        d, truth = _diagnose(bags, (name, ratio, seed), effect, params, pulse, ratio, seed)
        if d["verdict"]["missing_effect"] == effect:
            z += [abs(zi) for _, zi in _z_scores(d, truth)]
    need = stats.binom.ppf(0.01, len(z), stats.norm.cdf(2) - stats.norm.cdf(-2))
    assert len(z) >= N_CHECKS - 2 * len(STRICT)          # helmet dx, dz left out
    assert sum(zi <= 2 for zi in z) >= need, sorted(z)


# σ honesty with a noisy drive: independent realisations (one record per seed: the records of
# one seed share their drive-noise draw, so they are one event, not several). The muscle's
# delay/time-constant valley bends at this noise: its σ come from the profile likelihood
# (`analysis.identification.profile_likelihood`; with the linearised sandwich alone one record sat
# at τ −7.6σ).
NOISY_SEEDS = range(3, 11)


def test_fitted_values_within_2_sigma_with_a_drive_twice_as_noisy_as_the_head(bags):
    """Drive σ = 2 × head σ, 8 independent seeds each: |fit − truth| ≤ 2σ for at least the
    binomial 1 % quantile at 95.4 % (the sandwich σ of `diagnosis.robust`, which propagates
    the drive noise through the fitted model; for the named effect widened to its profile-
    likelihood interval)."""
    z = []
    for name in ("seat", "helmet", "muscle"):
        _, effect, params, pulse = CASES[name]
        for seed in NOISY_SEEDS:
            d, truth = _diagnose(bags, (name, 2.0, seed), effect, params, pulse, 2.0, seed)
            assert d["verdict"]["missing_effect"] == effect, d["verdict"]
            z += [abs(zi) for _, zi in _z_scores(d, truth)]
    need = stats.binom.ppf(0.01, len(z), stats.norm.cdf(2) - stats.norm.cdf(-2))
    print(f"noisy drive: {sum(zi <= 2 for zi in z)} of {len(z)} within 2σ (need {need:.0f}); "
          f"|z| {sorted(np.round(z, 1))}")
    assert len(z) == 7 * len(NOISY_SEEDS)           # ω, ζ; dm; t_delay, τ, K_m, C_m
    assert sum(zi <= 2 for zi in z) >= need, sorted(z)


@pytest.mark.parametrize("name,ratio,seed", NONE_RUNS)
def test_no_hidden_effect_gives_none(bags, name, ratio, seed):
    _, effect, params, pulse = CASES[name]
    d, truth = _diagnose(bags, (name, ratio, seed), effect, params, pulse, ratio, seed)
    assert truth["effect"] is None
    assert d["verdict"]["confidence"] == "none", d["verdict"]


@pytest.mark.parametrize("kind,mount,clock,ratio,seed", OUTSIDE)
def test_weak_physics_outside_the_library_is_never_high(bags, kind, mount, clock, ratio, seed):
    _, effect, params, pulse = CASES["none"]
    d, truth = _diagnose(bags, (kind, mount, clock, ratio, seed), effect, params, pulse, ratio,
                         seed, mount=mount, clock=clock or 0.0)
    if kind == "mount":     # the case is what it says: weak, near the noise floor
        assert 1.0 <= d["baseline_rms_over_noise"] <= 4.5, d["baseline_rms_over_noise"]
    assert d["verdict"]["confidence"] != "high", d["verdict"]


def test_independent_model_agrees_with_ours():
    """The two implementations of docs/design.md §4 agree on clean drives (ours: fixed-step RK4 over
    the sampled drive; heldout: adaptive RK45 on the analytic one): head z within 0.5 % of
    its peak, x and pitch rate within 0.5 % of theirs, for a slip effect and a pitch joint."""
    from atb_neck_ros.model import ModelSpec, build, simulate
    t = np.arange(0.0, heldout.T_END, heldout.DT)
    for name in ("muscle", "neck"):
        _, effect, params, pulse = CASES[name]
        theirs = heldout.Truth(effect, params, *pulse).head(t)
        eff = {"slip_joint": {"k1": heldout.SLIP["k1"], "c1": heldout.SLIP["c1"]},
               "slip_hardening": {"k2": heldout.SLIP["k2"]},
               effect: dict(heldout.PITCH_FIXED, **params) if "pitch" in effect else params}
        fx, fz = heldout.drive(t, *pulse)
        ours = simulate(build(ModelSpec(eff)), t, np.c_[fx, 0 * t, fz])
        for k, y in enumerate((ours.head_fx, ours.head_fz, ours.head_rate)):
            scale = np.abs(theirs[:, k]).max()
            assert np.abs(y - theirs[:, k]).max() <= 5e-3 * scale, (name, k)
