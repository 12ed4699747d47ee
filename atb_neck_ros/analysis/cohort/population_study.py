"""`atb-neck population`'s pipeline: a subjects file's records fitted on the batch engine
(stage 1), the population model over the subjects (stage 2, ``analysis/cohort/population.py``), and
the leave-one-subject-out check; returns the documents the command writes.

Stage 1 fits each record alone (``batch fit``: every record is a task, so the process pool
or a Dask cluster spreads them) and combines a subject's records on the ln scale by
precision weighting, with the Birge inflation when the records disagree by more than their
Jacobian σ say (:func:`population.combine`). The parameters fitted by default
(:func:`default_params`) are the slip joint's k1, c1 and the hardening k2, and — when the
config has seat coupling — its ω and ζ: the buttock/spine between seat and torso is the
subject's own body, and holding it at L7's biases k1 (docs/population.md gives the
synthetic cohort's numbers).

Leave-one-subject-out (LOSO): for each subject, the population of the *other* subjects plus
the subject's own anthropometry (covariates, and the segments the subjects file gives it)
predicts each of its records; beside it the subject's own fit and L7's model for everyone
(the config's values on L7's segments, the record's known helmet added). Each prediction is
a ``predict`` task on the same engine.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ...errors import UserError
from . import batch, population as pop

DEFAULT_PARAMS = ("effects.slip_joint.k1", "effects.slip_hardening.k2", "effects.slip_joint.c1")
SUBJECT_PARAMS = ("effects.seat_coupling.omega", "effects.seat_coupling.zeta")
MODELS = ("loso", "own", "l7")
MODEL_TITLES = {"loso": "population (leave-one-subject-out) + the subject's anthropometry",
                "own": "the subject's own fit", "l7": "L7's model for everyone"}


def default_params(spec) -> list:
    """k1, k2, c1 of the enabled slip effects, plus ω, ζ if seat coupling is enabled."""
    out = [k for k in DEFAULT_PARAMS if k.split(".")[1] in spec.effects]
    out += [k for k in SUBJECT_PARAMS if k.split(".")[1] in spec.effects]
    if not out:
        raise UserError("population: the config enables none of slip_joint, slip_hardening, "
                        "seat_coupling; name the parameters with --params")
    return out


def normalise(keys) -> list:
    return [k if k.startswith("effects.") else f"effects.{k}" for k in keys]


def with_values(cfg, values: dict, seg=None):
    """``cfg`` with parameter values {effects.<name>.<param>: v} (and segments ``seg``)."""
    from ... import config as cfgmod
    from ...model import ModelSpec
    eff = {k: dict(v) for k, v in cfg.spec.effects.items()}
    for key, v in values.items():
        _, name, p = key.split(".")
        eff[name][p] = float(v)
    s = cfg.spec
    out = cfg.with_spec(ModelSpec(eff, s.onset_threshold, s.max_step, s.segments))
    return cfgmod.with_segments(out, seg) if seg is not None else out


def covariates_of(subjects: dict) -> dict:
    """Covariate name -> value per subject (ln stature and ln body mass relative to L7's),
    for those every subject has."""
    from ...model import subjects as subjmod
    out = {}
    for name, field_, ref in (("ln_stature_ratio", "height_m", subjmod.L7_HEIGHT_M),
                              ("ln_mass_ratio", "mass_kg", subjmod.L7_MASS_KG)):
        if all(field_ in s.anthropometry for s in subjects.values()):
            out[name] = {sid: math.log(s.anthropometry[field_] / ref)
                         for sid, s in subjects.items()}
    return out


def log_scales(cfg, keys) -> tuple:
    """Per key: True = modelled on ln(value); False for a signed parameter (its range admits
    negative values, ``Param.lower < 0``: a neutral angle θ0), modelled as it is."""
    return tuple(p.lower >= 0 for _, p in batch.named_params(cfg.spec, keys))


def stage1(sf, fit_results: list, keys: list, logs=None) -> tuple:
    """Per subject (in file order), from its records' fit results: (ids, Y N×k on each
    key's scale (``logs``: ln, default, or the value), C N×k×k, details {sid: {...}},
    skipped [(record or subject, reason)])."""
    logs = np.ones(len(keys), bool) if logs is None else np.asarray(logs, bool)
    by_subject: dict = {}
    skipped = []
    for res in fit_results:
        if res["status"] != "ok":
            skipped.append((res["name"], res["error"]))
            continue
        doc = res["result"]
        cov = doc.get("covariance")
        vals = np.array([doc["parameters"][k]["value"] for k in keys], float)
        if cov is None or np.any(vals[logs] <= 0) or not np.all(np.isfinite(cov)):
            skipped.append((res["name"], "the fit gave no usable covariance or a value at 0 "
                            "(the ln scale needs a positive value)"))
            continue
        y, c = pop.to_scale(vals, np.array(cov, float), logs)
        by_subject.setdefault(res["subject"], []).append((res["name"], y, c, doc))
    ids, Y, C, details = [], [], [], {}
    for sid in sf.subjects:
        recs = by_subject.get(sid)
        if not recs:
            skipped.append((sid, "no record of this subject was fitted"))
            continue
        y, c, ratio = pop.combine([(r[1], r[2]) for r in recs])
        ids.append(sid)
        Y.append(y)
        C.append(c)
        on_bound = sorted({k for r in recs for k in keys if r[3]["parameters"][k]["on_bound"]})
        details[sid] = {"records": [r[0] for r in recs], "birge_ratio": ratio,
                        "on_bound": on_bound}
    return ids, np.array(Y), np.array(C), details, skipped


def _units(cfg, keys) -> dict:
    return {k: p.unit for k, (_, p) in zip(keys, batch.named_params(cfg.spec, keys))}


def population_doc(P: pop.Population, ids, Y, C, keys, units, covs) -> dict:
    """The population.json parameters / correlation / subjects sections."""
    logs = P.logs
    params = {key: _parameter_doc(P, key, units[key], ln)
              for key, ln in zip(keys, logs)}
    corr = {a: {b: {"r": _num(P.correlation[i, j]),
                    "ci95": [_num(P.correlation_ci[i, j, 0]), _num(P.correlation_ci[i, j, 1])]}
                for j, b in enumerate(keys) if j != i} for i, a in enumerate(keys)}
    subjects = {}
    for i, sid in enumerate(ids):
        v = pop.from_scale(Y[i], logs)
        sig = np.where(logs, v, 1.0) * np.sqrt(np.diag(C[i]))
        subjects[sid] = {k: {"value": float(v[j]), "sigma": float(sig[j]), "unit": units[k]}
                         for j, k in enumerate(keys)}
        subjects[sid]["covariates"] = {c: vals[sid] for c, vals in covs.items()}
    return {"parameters": params, "correlation": corr, "subjects": subjects,
            "names": list(keys), "scales": ["ln" if ln else "linear" for ln in logs],
            "scale_mean": P.log_mean().tolist(), "scale_covariance": P.log_cov().tolist(),
            "covariate_centre": P.covariate_center}


def _parameter_doc(P, key, unit, ln: bool) -> dict:
    """One parameter's typical value, spread and 95 % intervals in its unit: on the ln
    scale the geometric mean and the SD of ln (≈ CV); a signed one's mean and SD as they
    are (no CV)."""
    m = P.marginals[key]
    back = math.exp if ln else float
    d = {"unit": unit, "scale": "ln" if ln else "linear",
         "mean": back(m.b[0]), "mean_ci95": [back(v) for v in m.b_ci[0]],
         "sd": m.sd, "sd_ci95": list(m.sd_ci),
         "sd_unit": "1 (SD of ln value)" if ln else unit,
         "cv": math.sqrt(math.expm1(m.sd ** 2)) if ln else None,
         "cv_ci95": [math.sqrt(math.expm1(v ** 2)) for v in m.sd_ci] if ln else None,
         "range95": [back(m.b[0] - 1.959964 * m.sd), back(m.b[0] + 1.959964 * m.sd)],
         "covariate": P.covariates[key], "q": m.q, "dof": m.dof,
         "loso_ln_rms" if ln else "loso_rms": P.loso.get(key, {})}
    if P.covariates[key] is not None:
        d["slope"] = float(m.b[1])
        d["slope_ci95"] = [float(v) for v in m.b_ci[1]]
        d["slope_unit"] = (f"ln({unit}) per unit of {P.covariates[key]}" if ln else
                           f"{unit} per unit of {P.covariates[key]}")
    return d


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def anthropometry_doc(sf, ids) -> dict | None:
    """Mean and covariance of (ln stature, ln body mass) over the subjects: what the
    population envelope draws new subjects' sizes from (normal on the ln scale)."""
    rows = [(sf.subjects[s].anthropometry.get("height_m"), sf.subjects[s].anthropometry.get(
        "mass_kg")) for s in ids]
    if len(rows) < 3 or any(h is None or m is None for h, m in rows):
        return None
    L = np.log(np.array(rows, float))
    return {"variables": ["ln height_m", "ln mass_kg"], "mean": L.mean(axis=0).tolist(),
            "cov": np.cov(L.T, ddof=1).tolist(),
            "height_m": {"geometric_mean": float(np.exp(L[:, 0].mean())),
                         "min": float(np.exp(L[:, 0].min())), "max": float(np.exp(L[:, 0].max()))},
            "mass_kg": {"geometric_mean": float(np.exp(L[:, 1].mean())),
                        "min": float(np.exp(L[:, 1].min())), "max": float(np.exp(L[:, 1].max()))}}


def typical_segments(anthro: dict | None, stated=()):
    """Segments of the typical subject: L7's scaled to the cohort's geometric-mean stature
    and mass (model/subjects.py's rule); when the subjects give no sizes, the segments every
    subject states alike (``stated``: the subjects' segments; a volunteer set sharing one
    head), else L7's."""
    from ...model import subjects as subjmod
    from ...model.segments import L7
    if anthro is None:
        stated = list(stated)
        return stated[0] if stated and all(s == stated[0] for s in stated) else L7
    a = {"height_m": anthro["height_m"]["geometric_mean"],
         "mass_kg": anthro["mass_kg"]["geometric_mean"]}
    return subjmod.derive(a, where="typical subject")[0]


def loso_jobs(sf, cfg, ids, Y, C, keys, covs, P_full: pop.Population) -> list:
    """The predict jobs of the leave-one-subject-out check: per record of each fitted
    subject, three models (:data:`MODELS`)."""
    from ...model import subjects as subjmod
    from ...model.segments import L7
    from ...model.effects import REGISTRY
    out = []
    names = {c: np.array([covs[c][s] for s in ids]) for c in covs}
    for i, sid in enumerate(ids):
        keep = np.arange(len(ids)) != i
        sub_cov = {c: v[keep] for c, v in names.items()}
        P = _refit_with(P_full, Y[keep], C[keep], keys, sub_cov)
        pred = pop.from_scale(P.log_mean({c: covs[c][sid] for c in covs}), P.logs)
        models = {"loso": dict(zip(keys, pred)),
                  "own": dict(zip(keys, pop.from_scale(Y[i], P.logs)))}
        subject = sf.subjects[sid]
        for rec in sf.records:
            if rec.subject != sid:
                continue
            seg = subjmod.record_segments(subject, rec)
            l7_seg = L7 if rec.helmet["dm"] <= 0 else \
                REGISTRY["helmet_mass"].segments(rec.helmet, L7)
            cfgs = {"loso": with_values(cfg, models["loso"], seg),
                    "own": with_values(cfg, models["own"], seg),
                    "l7": cfgmod_with_segments(cfg, l7_seg)}
            for model in MODELS:
                job = batch.Job(f"{rec.name}__{model}", str(rec.bag), "predict",
                                replace(cfgs[model], source=f"{model}:{rec.name}"),
                                sid, rec.helmet)
                out.append(replace(job, key=batch.cache_key(job)))
    return out


def cfgmod_with_segments(cfg, seg):
    from ... import config as cfgmod
    return cfgmod.with_segments(cfg, seg)


def _refit_with(P_full, Y, C, keys, covs) -> pop.Population:
    """The population of a subset of subjects with the covariates the full one kept (the
    choice is not re-made per fold: it is what is being tested)."""
    margs, centre = {}, {c: float(v.mean()) for c, v in covs.items()}
    for j, key in enumerate(keys):
        c = P_full.covariates[key]
        x = None if c is None else covs[c] - centre[c]
        margs[key] = pop.marginal(Y[:, j], C[:, j, j], x)
    k = len(keys)
    return pop.Population(tuple(keys), margs, dict(P_full.covariates), centre,
                          np.eye(k), np.stack([np.eye(k)] * 2, axis=-1), logs=P_full.logs)


def loso_doc(results: list) -> dict:
    """Per record and model, the head z RMS error and peaks; per model, the medians."""
    recs: dict = {}
    for r in results:
        rec, model = r["name"].rsplit("__", 1)
        d = recs.setdefault(rec, {"subject": r["subject"]})
        if r["status"] != "ok":
            d[model] = {"error": r["error"]}
            continue
        row = r["row"]
        d["head_fz_peak_measured_G"] = row["head_fz_peak_measured_G"]
        d[model] = {"head_fz_rms_G": row["head_fz_rms_G"],
                    "head_fz_peak_predicted_G": row["head_fz_peak_predicted_G"],
                    "head_fz_peak_error_G": row["head_fz_peak_predicted_G"]
                    - row["head_fz_peak_measured_G"]}
    summary = {}
    for model in MODELS:
        rms = [d[model]["head_fz_rms_G"] for d in recs.values() if "head_fz_rms_G" in
               d.get(model, {})]
        pk = [abs(d[model]["head_fz_peak_error_G"]) for d in recs.values()
              if "head_fz_peak_error_G" in d.get(model, {})]
        summary[model] = {"title": MODEL_TITLES[model], "records": len(rms),
                          "head_fz_rms_G_median": float(np.median(rms)) if rms else None,
                          "head_fz_rms_G_max": float(np.max(rms)) if rms else None,
                          "head_fz_peak_abs_error_G_median": float(np.median(pk)) if pk else None,
                          "head_fz_peak_abs_error_G_max": float(np.max(pk)) if pk else None}
    return {"metric": "head z specific force, predicted − measured, over the fit window "
                      "(−20 to +300 ms from impact), unfiltered; peaks gravity removed",
            "units": "G", "models": MODEL_TITLES, "summary": summary, "records": recs}


def fit_jobs(sf, cfg, keys) -> list:
    """The per-record fit jobs of subjects file ``sf`` (model/subjects.py); UserError naming
    the file when it lists no records or a record's bag is missing."""
    if not sf.records:
        raise UserError(f"--subjects {sf.path}: lists no records (add 'records:', each a "
                        "bag directory and its subject; docs/subjects.md)")
    try:
        return batch.jobs([str(sf.path)], "fit", cfg, params=keys)
    except UserError as e:
        msg = str(e).removeprefix("batch: ")
        raise UserError(f"--subjects {sf.path}: {msg}") from None


def check_subjects_path(path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise UserError(f"--subjects {path}: no such file (a subjects file, see "
                        "docs/population.md)")
    return p
