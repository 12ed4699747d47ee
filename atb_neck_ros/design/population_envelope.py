"""A helmet limit for a population, not for L7 (``atb-neck envelope --population``).

The thesis's program asks for "limiting design criteria for future helmet/helmet-mounted
systems" (ch. 1); a limit computed on one subject (L7) says nothing of the others. Here each
case of the envelope's grid (added mass × CG) is run on subjects *drawn from the population*
(``atb-neck population``'s population.json):

* size: (ln stature, ln body mass) ~ N(mean, cov) of the fitted subjects; segments from that
  size by the subjects-file rule (``model/subjects.py``: L7's scaled by stature and mass);
* parameters: ln θ ~ N(ln-mean + slope·(covariate − centre), D R D) — the population's
  geometric means, covariate slopes, between-subject SDs and correlation; a draw outside the
  physiological bounds is redrawn (not a plausible subject);
* each subject's own limit along the mass grid (the envelope's rule: the largest added mass
  with every margin ≥ 0, interpolated to the limiting criterion; ``envelope.limit_of``);
* the population limit at fraction p: the (1 − p) quantile of the subjects' limits — the
  added mass at which a fraction p of the population keeps every margin.

Beside it, the L7-only limit: the config as given (L7's segments and values) on the same grid.
Pure functions; the command runs the cases on a process pool (:func:`run`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..model import ModelSpec
from ..model.effects import REGISTRY
from . import envelope as env

FRACTION = 0.95
N_SUBJECTS = 100


@dataclass(frozen=True)
class PopulationModel:
    """What population.json says about drawing a subject (each parameter on its scale)."""

    names: tuple
    log_mean: np.ndarray
    log_cov: np.ndarray
    slopes: dict              # name -> (covariate, slope) for parameters with a covariate
    centre: dict              # covariate -> its centre
    anthro_mean: np.ndarray | None     # (ln height m, ln mass kg)
    anthro_cov: np.ndarray | None
    synthetic: bool
    provenance: str | None
    logs: tuple = ()          # per name: drawn on ln (True) or as the value (a signed one)


def load_population(doc: dict, spec: ModelSpec, source: str = "population.json"):
    """Validate a population.json (``atb-neck population``) against the config's effects."""
    what = "a population file (write one with atb-neck population)"
    # each parameter on its scale (ln, or the value of a signed one); files written before
    # signed parameters had "log_mean" / "log_covariance", every one on ln
    keys = ("names", "scale_mean", "scale_covariance") if "scale_mean" in doc else \
        ("names", "log_mean", "log_covariance")
    names, mean, cov = env.read_gaussian(doc, spec, source, keys, what)
    scales = doc.get("scales") or ["ln"] * len(names)
    if len(scales) != len(names) or not set(scales) <= {"ln", "linear"}:
        raise UserError(f"{source}: scales do not match {len(names)} parameters")
    params = doc.get("parameters")
    if not isinstance(params, dict):
        raise UserError(f"{source}: not {what}")
    slopes = {n: (params[n]["covariate"], float(params[n]["slope"])) for n in names
              if params.get(n, {}).get("covariate")}
    a = doc.get("anthropometry")
    am = ac = None
    if a:
        am, ac = np.array(a["mean"], float), np.array(a["cov"], float)
    return PopulationModel(names, mean, cov, slopes,
                           dict(doc.get("covariate_centre") or {}), am, ac,
                           bool(doc.get("synthetic")), doc.get("provenance"),
                           tuple(s == "ln" for s in scales))


def draw_subjects(pm: PopulationModel, n: int, seed: int = 0, max_tries: int = 200) -> list:
    """``n`` subjects: [(size {height_m, mass_kg} or {}, {effect: {param: value}})], seeded."""
    from ..model.subjects import L7_HEIGHT_M, L7_MASS_KG
    rng = np.random.default_rng(seed)
    logs = np.array(pm.logs or (True,) * len(pm.names))
    lo = np.array([_param(k).lower for k in pm.names])
    hi = np.array([_param(k).upper for k in pm.names])
    out, tries = [], 0
    while len(out) < n:
        tries += 1
        if tries > max_tries * n:
            raise UserError("the population puts almost every drawn subject outside the "
                            "physiological bounds; cannot draw subjects")
        size, covs = {}, {}
        if pm.anthro_mean is not None:
            lh, lm = rng.multivariate_normal(pm.anthro_mean, pm.anthro_cov, method="eigh")
            size = {"height_m": math.exp(lh), "mass_kg": math.exp(lm)}
            covs = {"ln_stature_ratio": lh - math.log(L7_HEIGHT_M),
                    "ln_mass_ratio": lm - math.log(L7_MASS_KG)}
        ln = rng.multivariate_normal(pm.log_mean, pm.log_cov, method="eigh")
        for j, key in enumerate(pm.names):
            if key in pm.slopes:
                c, b = pm.slopes[key]
                ln[j] += b * (covs.get(c, pm.centre.get(c, 0.0)) - pm.centre.get(c, 0.0))
        x = np.where(logs, np.exp(ln), ln)
        if np.all((x >= lo) & (x <= hi)):
            over: dict = {}
            for key, v in zip(pm.names, x):
                _, eff, p = key.split(".")
                over.setdefault(eff, {})[p] = float(v)
            out.append((size, over))
    return out


def _param(key):
    _, eff, p = key.split(".")
    return REGISTRY[eff].param(p)


def subject_base(base: ModelSpec, size: dict) -> ModelSpec:
    """``base`` on the segments of a subject of ``size`` (model/subjects.py's rule)."""
    if not size:
        return base
    from ..model.subjects import derive
    seg, _ = derive(size, where="drawn subject")
    return ModelSpec(base.effects, base.onset_threshold, base.max_step, seg)


@dataclass(frozen=True)
class PopulationSweep:
    base: ModelSpec
    subjects: list            # draw_subjects' output
    cases: list               # envelope.Case (one drive)
    drives: list
    joint: str | None
    tol_name: str

    def job(self, j: int) -> dict:
        s, c = divmod(j, len(self.cases))
        size, over = self.subjects[s]
        case = self.cases[c]
        spec = env.case_spec(subject_base(self.base, size), case, self.joint, over)
        row = env.run_case(spec, case, self.drives[case.drive], self.tol_name)
        row["subject"] = s
        return row


def run(sweep: PopulationSweep, jobs: int | None = None, progress=None) -> list:
    """Every (subject, case) row, subject-major, on ``jobs`` processes (design/sweep.py)."""
    from .sweep import run_jobs
    return run_jobs(sweep, len(sweep.subjects) * len(sweep.cases), jobs, progress)


def subject_limits(rows: list, criteria=env.CRITERIA) -> dict:
    """{(drive, posture, dx, dz): [each subject's limit dict]} (envelope's rule)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["drive"], r["posture_deg"], r["dx_m"], r["dz_m"]), {}) \
            .setdefault(r["subject"], []).append(r)
    return {line: [env.limit_of(sorted(g, key=lambda r: r["dm_kg"]), 1.0, "u_{}", criteria)
                   for _, g in sorted(by_s.items())]
            for line, by_s in groups.items()}


def population_limit(limits: list, fraction: float = FRACTION) -> dict:
    """The added mass a ``fraction`` of the subjects keep every margin at: the largest m
    with at least ⌈fraction·N⌉ subject limits ≥ m (the lower quantile of their limits) (a subject failing at the lightest mass counts as −∞, one passing
    the heaviest as +∞); ``beyond_grid`` when that quantile passes the whole grid."""
    v = np.array([-math.inf if lim["dm_limit_kg"] is None else
                  (math.inf if lim["beyond_grid"] else lim["dm_limit_kg"]) for lim in limits])
    # the largest mass m with #(limit_i ≥ m) ≥ ⌈fraction·N⌉: the ⌈fraction·N⌉-th largest
    need = math.ceil(fraction * len(v) - 1e-9)
    q = float(np.sort(v)[len(v) - need])
    grid_max = max((lim["dm_max_grid_kg"] or 0.0) for lim in limits)
    by, lightest_by = {}, {}                 # subjects per limiting criterion
    for lim in limits:
        if lim["limited_by"]:
            by[lim["limited_by"]] = by.get(lim["limited_by"], 0) + 1
            if lim["dm_limit_kg"] is None:       # failed even the grid's lightest mass
                lightest_by[lim["limited_by"]] = lightest_by.get(lim["limited_by"], 0) + 1
    return {"fraction": fraction, "subjects": len(limits),
            "dm_limit_kg": None if q == -math.inf else (grid_max if q == math.inf else q),
            "beyond_grid": q == math.inf,
            "passing_whole_grid": int(np.sum(v == math.inf)),
            "failing_lightest": int(np.sum(v == -math.inf)),
            "subject_limits_kg": {"min": _fin(np.min(v)), "median": _fin(np.median(v)),
                                  "max": _fin(np.max(v))},
            "limited_by": by, "failing_lightest_by": lightest_by}


def _fin(x):
    """A subject limit for the JSON: kg, or "beyond_grid" / "fails_lightest"."""
    if x == math.inf:
        return "beyond_grid"
    return "fails_lightest" if x == -math.inf else float(x)


def guidance_of(lines: list, oc_to_head_cg, segments) -> dict:
    """The published guides (design/guidance.py) against the neck-only limit lines, for the
    population's limit (``population``) and the config's own model alone (``config_only``):
    {who: {guide: guidance.compare's result}}."""
    from . import guidance
    l7 = guidance.carries_l7_helmet(segments)
    neck = [ln for ln in lines if ln["criteria"] == "neck_only"]
    return {who: {name: guidance.compare(g, neck, oc_to_head_cg, which=key, l7_helmet=l7)
                  for name, g in guidance.guides().items()}
            for who, key in (("population", "population"), ("config_only", "l7_only"))}
