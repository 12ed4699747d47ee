"""The completeness test of the diagnosis (`analysis.identification.completeness`) against its own
promise: a correct model is called incomplete in at most ALPHA of records, whatever the drive
sensor's noise. Records from the independent held-out generator (`heldout.py`), the config being
the truth itself (so the residual is noise only), with a drive σ 1× and 2× the head's — the
case where a fixed bound from the quiet segment had rejected a correct pitch-joint model (its
head-z residual wanders with the drive noise through the slip mode, and a correct muscle
model's head-z variance is 1.3× the quiet one during the impact)."""

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from atb_neck_ros import config
from atb_neck_ros.analysis.identification import completeness
from atb_neck_ros.analysis.identification.fitting import make_problem
from atb_neck_ros.analysis.evaluation.runs import run

from . import heldout

ROOT = Path(__file__).resolve().parents[2]
CASES = {c[0]: c for c in heldout.CASES}
SEEDS = range(100, 112)


def _truth_config(name):
    cfg = replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
    _, effect, params, _ = CASES[name]
    if effect is None:
        return cfg
    p = dict(heldout.PITCH_FIXED, **params) if "pitch" in effect else dict(params)
    return replace(cfg, spec=cfg.spec.with_effect(effect, p))


def test_a_correct_model_is_called_incomplete_at_most_alpha_of_the_time(tmp_path):
    """Independent records (one noise draw each) of three truths (no effect, head pitch,
    active muscle) × drive σ 1× and 2× the head's × 12 seeds = 72 records: the count called
    incomplete must not exceed the binomial 99 % quantile at ALPHA (3 of 72 at 1 %).
    Miscalibration shows: at a real false-alarm rate of 10 % the count stays ≤ 3 with
    probability 0.06 (the fixed quiet-segment bound rejected both pitch records of one
    drive-noise draw in 16)."""
    failed, n = [], 0
    for name in ("none", "head", "muscle"):
        cfg = _truth_config(name)
        _, effect, params, pulse = CASES[name]
        for ratio in (1.0, 2.0):
            for seed in SEEDS:
                path = tmp_path / f"{name}_{ratio}_{seed}"
                heldout.make_bag(path, effect, params, pulse, ratio * heldout.HEAD_SIGMA,
                                 seed=seed)
                problem = make_problem(run(cfg, path))
                st = completeness.residual_stats(SimpleNamespace(spec=cfg.spec), problem)
                n += 1
                if not completeness.consistent(None, problem, st):
                    failed.append((name, ratio, seed, {k: (round(v["variance_ratio"], 2),
                                   round(v["portmanteau"])) for k, v in st.items()
                                   if not v["consistent"]}))
    allowed = stats.binom.ppf(0.99, n, completeness.ALPHA)
    print(f"called incomplete: {len(failed)} of {n} (allowed {allowed:.0f}): {failed}")
    assert len(failed) <= allowed, failed


def test_drive_noise_responses_are_reproducible_and_nested(tmp_path):
    """The first k of a longer Monte Carlo run are the run of k (the sandwich and the
    completeness test share draws), and a noise-free drive gives zero responses."""
    _, effect, params, pulse = CASES["none"]
    heldout.make_bag(tmp_path / "b", effect, params, pulse, heldout.HEAD_SIGMA, seed=1)
    cfg = _truth_config("none")
    problem = make_problem(run(cfg, tmp_path / "b"))
    short = completeness.drive_noise_responses(problem, cfg.spec, 4, seed=3)
    fresh = make_problem(run(cfg, tmp_path / "b"))
    long_ = completeness.drive_noise_responses(fresh, cfg.spec, 10, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(short, long_[:4]))
    assert np.std(short[0]) > 0
    quiet = replace(problem, drive_noise=(0.0, 0.0, 0.0))
    quiet.__dict__.pop("_noise_responses", None)
    assert not np.any(completeness.drive_noise_responses(quiet, cfg.spec, 3)[0])


@pytest.mark.parametrize("name", ["none"])
def test_structure_far_above_the_noise_is_found(tmp_path, name):
    """Power: a 2 ms head-clock offset (baseline residual several noise floors) is called
    incomplete under the otherwise correct config, on head z."""
    _, effect, params, pulse = CASES[name]
    heldout.make_bag(tmp_path / "c", effect, params, pulse, heldout.HEAD_SIGMA, seed=2,
                     clock_offset=2e-3)
    cfg = _truth_config(name)
    problem = make_problem(run(cfg, tmp_path / "c"))
    st = completeness.residual_stats(SimpleNamespace(spec=cfg.spec), problem)
    assert not st["head_fz"]["consistent"], st["head_fz"]
