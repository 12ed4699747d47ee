"""Effects that interact, found together: ladders on bags we did not make (`heldout.py`, the
independent implementation, several hidden effects at once, noise on every sensor).

Families (the program's normal case is a helmet on a neck that also rotates):

- helmet + head pitch, at the thesis factorial's masses and forward CG offsets (1.36 / 2.73 kg
  × 0 / 2.54 / 5.08 cm; 0 kg is the single head-pitch family of `test_heldout_verdicts`);
- the same on a soft head (S1 60 N·m/rad, V1 1 N·m·s/rad) at 10 G, where head pitch fitted
  alone bends furthest (S1 10.5, V1 0: an undamped joint that amplifies the drive noise);
- helmet + neck pitch; helmet + active muscle; head pitch + active muscle.

Each record's ladder (from l7_slip, driven by the seat IMU) must add exactly the hidden effects,
name its last one ``high``, and end with ``none`` — the residual consistent with the noise;
the fitted values of the final chain (its last joint refit) lie within 2σ of the truth at the
binomial rate honest σ give. Over every diagnosis made here, ``none`` is never said while the
residual fails completeness.

`--heldout-grid quick` (pytest's option, the default) runs one record per family, each its own
seed (11–17); `full` the whole factorial at drive/head σ ½, 1 and 2, twice, each record its own
seed (101, 102, …). Seeds were chosen before the runs, not after. Only the assertions read the
truths.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from atb_neck_ros import config
from atb_neck_ros.analysis.identification import completeness
from atb_neck_ros.analysis.identification.ladder import ladder
from atb_neck_ros.analysis.evaluation.runs import run

from test import atb as shared

from . import heldout

ROOT = Path(__file__).resolve().parents[2]
GRID = shared.OPTIONS["heldout_grid"]          # ./scripts/test --heldout-grid full
HEAD = {"S1": 150.0, "V1": 1.5}                    # the single head-pitch case's joint
SOFT_HEAD = {"S1": 60.0, "V1": 1.0}                # a soft head: the joint bends most alone
NECK = {"S1": 400.0, "V1": 2.0}
MUSCLE = {"t_delay": 0.020, "tau": 0.015, "K_m": 15000.0, "C_m": 150.0}
PULSE = {"head": (7.0, 0.030, 1.5), "neck": (9.0, 0.035, 1.5), "muscle": (10.0, 0.035, 1.0),
         "soft": (10.0, 0.035, 0.5)}


def _helmet(dm, dx):
    return {"dm": dm, "dx": dx, "dz": 0.0}


def _family(name, dm=1.36, dx=0.0254):
    if name == "helmet+head":
        return {"head_pitch": HEAD, "helmet_mass": _helmet(dm, dx)}, PULSE["head"]
    if name == "helmet+soft head":  # the code before joint refits said `none` at 100 floors
        return {"head_pitch": SOFT_HEAD, "helmet_mass": _helmet(dm, dx)}, PULSE["soft"]
    if name == "helmet+neck":
        return {"neck_pitch": NECK, "helmet_mass": _helmet(dm, dx)}, PULSE["neck"]
    if name == "helmet+muscle":
        return {"active_muscle": MUSCLE, "helmet_mass": _helmet(dm, 0.0)}, PULSE["muscle"]
    if name == "head+muscle":
        return {"head_pitch": HEAD, "active_muscle": MUSCLE}, PULSE["head"]
    raise KeyError(name)


FACTORIAL = [(dm, dx) for dm in (1.36, 2.73) for dx in (0.0, 0.0254, 0.0508)]
if GRID == "full":          # every record its own draw: seeds 101, 102, … in this order
    _GRID = [("helmet+head", dm, dx, ratio) for dm, dx in FACTORIAL
             for ratio in (0.5, 1.0, 2.0) for _ in (1, 2)] + \
        [("helmet+soft head", dm, dx, ratio) for dm, dx in FACTORIAL if dx > 0
         for ratio in (0.5, 1.0, 2.0) for _ in (1, 2)] + \
        [(fam, 1.36, 0.0254, ratio) for fam in ("helmet+neck", "helmet+muscle", "head+muscle")
         for ratio in (0.5, 1.0, 2.0) for _ in (1, 2)]
    RECORDS = [(*r, 101 + k) for k, r in enumerate(_GRID)]
else:      # every record its own drive-noise draw (a seed's records share one)
    RECORDS = [("helmet+head", 2.73, 0.0508, 1.0, 11), ("helmet+head", 1.36, 0.0254, 2.0, 12),
               ("helmet+head", 2.73, 0.0, 0.5, 13), ("helmet+neck", 1.36, 0.0254, 1.0, 14),
               ("helmet+muscle", 1.36, 0.0, 1.0, 15), ("head+muscle", 1.36, 0.0, 1.0, 16),
               ("helmet+soft head", 2.73, 0.0508, 1.0, 17)]
# A chain ends `high` + `none` only if two completeness tests pass (its last step's, and the
# baseline's of the diagnosis that ends it), each a false alarm in ALPHA of correct records:
# records that fall short are allowed up to the binomial 99 % quantile at 2·ALPHA, counted
# over distinct noise draws: seeds (the records of one seed share their standard normals
# whatever the σ ratio, so they are one event: a full grid with seeds 11 and 12 at three
# ratios failed all of seed 11's pitch records and none of seed 12's).
DRAWS = sorted({r[4] for r in RECORDS})
ALLOWED = int(stats.binom.ppf(0.99, len(DRAWS), 2 * completeness.ALPHA))

_LADDERS = {}


def _ladder(tmp_path_factory, fam, dm, dx, ratio, seed):
    key = (fam, dm, dx, ratio, seed)
    if key not in _LADDERS:
        effects, pulse = _family(fam, dm, dx)

        def build(d):       # once a session for every worker (test.atb.once)
            path = d / "_".join(map(str, key))
            heldout.make_bag(path, effects, None, pulse, ratio * heldout.HEAD_SIGMA, seed=seed)
            cfg = replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
            return ladder(run(cfg, path))
        steps = shared.once(tmp_path_factory, f"chain_{shared.key(key)}", build)
        _LADDERS[key] = (steps, effects)
        print(f"{key}: " + " → ".join(f"{s['added']} ({s['confidence']}, "
                                      f"{s['combined_over_floor']:.2f}× floor)"
                                      for s in steps[1:]) + f"; {steps[-1].get('stop', '')}")
    return _LADDERS[key]


def _final_z(steps, effects):
    """(param, z) of the final chain against the truth: the last step's joint fit, with the
    σ the diagnosis gave (the named effect's own, and its joint refit's for the earlier ones).
    Parameters the record cannot determine (a zero Jacobian column: a helmet's CG offset with
    no pitch joint) are left out."""
    d, name = steps[-1]["diagnosis"], steps[-1]["added"]
    cand = next(c for c in d["candidates"] if c["effect"] == name)
    sigma = {f"effects.{name}.{k}": v for k, v in cand["uncertainty"].items()}
    sigma.update({m["param"]: m["sigma"] for m in cand["refit"]})
    f = d.fits[name]
    cols = {f"effects.{n}.{p.name}": np.linalg.norm(f.jac[:, i])
            for i, (n, p) in enumerate(f.free)}
    final = steps[-1]["config"].spec.effects
    out = []
    for eff, params in effects.items():
        for k, v in params.items():
            key = f"effects.{eff}.{k}"
            if key in sigma and sigma[key] > 0 and cols.get(key, 0.0) > 1e-9:
                out.append((key, (final[eff][k] - v) / sigma[key]))
    return out


@pytest.mark.parametrize("fam,dm,dx,ratio,seed", RECORDS)
def test_interacting_effects_are_found_together(tmp_path_factory, fam, dm, dx, ratio, seed):
    """Every record: the ladder adds exactly the hidden effects, the helmet's mass among the
    fitted values checked (`_final_z`), and its end is honest (`none` only at the floor)."""
    steps, effects = _ladder(tmp_path_factory, fam, dm, dx, ratio, seed)
    added = [s["added"] for s in steps[1:]]
    assert set(added) == set(effects), (added, steps[-1].get("stop"))
    assert steps[-1].get("stop_confidence") in ("none", "ambiguous"), steps[-1].get("stop")
    z = _final_z(steps, effects)
    print(f"{fam} {dm} kg {dx} m σ×{ratio}: " + ", ".join(f"{k} {zi:+.1f}σ" for k, zi in z))
    assert any(k == "effects.helmet_mass.dm" for k, _ in z) or "helmet_mass" not in effects


def test_chains_end_high_at_the_noise_floor_but_for_the_false_alarm_rate(tmp_path_factory):
    """The last step `high` and the ladder's end `none` (the residual consistent with the
    noise), in every record but at most ALLOWED drive-noise draws."""
    short = []
    for rec in RECORDS:
        steps, effects = _ladder(tmp_path_factory, *rec)
        if not (steps[-1]["confidence"] == "high" and steps[-1].get("stop_confidence") == "none"):
            short.append((rec, steps[-1]["confidence"], steps[-1]["reason"][:200],
                          steps[-1].get("stop", "")[:200]))
    print(f"short of high + none: {len(short)} draws (allowed {ALLOWED}): {short}")
    assert len({r[4] for r, *_ in short}) <= ALLOWED, short


def test_fitted_values_of_the_chains_within_2_sigma_at_the_binomial_rate(tmp_path_factory):
    """|fit − truth| ≤ 2σ for at least the binomial 1 % quantile of all checks at 95.4 %."""
    z = []
    for rec in RECORDS:
        steps, effects = _ladder(tmp_path_factory, *rec)
        if set(s["added"] for s in steps[1:]) == set(effects):
            z += [abs(zi) for _, zi in _final_z(steps, effects)]
    need = stats.binom.ppf(0.01, len(z), stats.norm.cdf(2) - stats.norm.cdf(-2))
    print(f"chains: {sum(zi <= 2 for zi in z)} of {len(z)} within 2σ (need {need:.0f})")
    assert len(z) >= 4 * len(RECORDS)
    assert sum(zi <= 2 for zi in z) >= need, sorted(z)


def test_a_joint_refit_that_moves_an_earlier_effect_says_so(tmp_path_factory):
    """The helmet step of a helmet + head-pitch ladder re-estimates the head pitch joint that
    had bent to mimic the helmet; the verdict names each parameter moved by more than its σ."""
    steps, _ = _ladder(tmp_path_factory, *RECORDS[0])
    moved = [m for st in steps[2:] for m in st["diagnosis"]["verdict"].get("refit_moved", [])]
    assert moved and all(abs(m["moved_sigma"]) > 1 for m in moved), moved
    assert all(m["param"].startswith("effects.head_pitch.") for m in moved), moved
    assert "the joint refit moved effects.head_pitch." in steps[2]["reason"]


def test_none_is_never_said_over_a_residual_that_fails_completeness(tmp_path_factory):
    """Every diagnosis of every ladder above (each step's, and the one that ended it)."""
    seen = 0
    for rec in RECORDS:
        steps, _ = _ladder(tmp_path_factory, *rec)
        for d in [st[k] for st in steps for k in ("diagnosis", "stop_diagnosis") if k in st]:
            v = d["verdict"]
            seen += 1
            if v["confidence"] == "none":
                assert v["completeness"]["consistent"], v
    assert seen >= 2 * len(RECORDS)
