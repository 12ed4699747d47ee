"""`atb-neck population --subjects FILE --config CFG -o DIR`: per-subject fits on the batch
engine, the population model (analysis/population.py), the leave-one-subject-out check;
writes DIR/population.json, DIR/subjects.csv, DIR/typical.yaml and two PNGs."""

from __future__ import annotations

import csv
import json
import math
import sys
import time
from pathlib import Path

from . import format as fmt
from . import options as opt
from ..errors import UserError


def _say(msg):
    print(f"population: {msg}", file=sys.stderr, flush=True)


def _batch(jobs, out_dir, a, client, label):
    from ..analysis import batch
    show = fmt.BatchProgress()

    def progress(done, total, failed, cached, rate, eta, res):
        if res is not None and res["status"] != "ok":
            _say(f"failed {res['name']}: {res['error']}")
        if done == total or res is None:
            show(done, total, failed, cached, rate, eta, None)
    _say(f"{label}: {len(jobs)} runs")
    return batch.run_batch(jobs, out_dir, workers=a.jobs, client=client, progress=progress)


def cmd_population(a) -> int:
    import numpy as np

    from .. import config
    from ..analysis import population as pop
    from ..analysis import population_study as study
    from ..analysis import batch
    from ..model import subjects as subjmod
    t0 = time.perf_counter()
    path = study.check_subjects_path(a.subjects)
    cfg = config.load(a.config)
    sf = subjmod.load(path)
    keys = study.normalise(a.params) if a.params else study.default_params(cfg.spec)
    if len(set(keys)) != len(keys):
        raise UserError("--params: a parameter is named twice")
    units = {k: p.unit for k, (_, p) in zip(keys, batch.named_params(cfg.spec, keys))}
    if len(sf.subjects) < 3:
        raise UserError(f"{path}: {len(sf.subjects)} subject(s); a population needs at least 3")
    if a.jobs is not None and a.jobs < 1:
        raise UserError("--jobs needs ≥ 1 worker")
    jobs = study.fit_jobs(sf, cfg, keys)          # a bad records list: before any output
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    synthetic = bool(sf.provenance and "SYNTHETIC" in sf.provenance.upper())
    if synthetic:
        _say(f"NOTE: {sf.provenance}")
    with batch.engine(a.dask_scheduler, a.dask_local, a.jobs) as (client, engine):
        _say(f"{len(sf.subjects)} subjects, {len(jobs)} records, fitting "
             f"{', '.join(k.split('.', 1)[1] for k in keys)} with {cfg.source} ({engine})")
        try:
            fits = _batch(jobs, out / "fits", a, client, "stage 1, per-record fits")
            logs = study.log_scales(cfg, keys)
            ids, Y, C, details, skipped = study.stage1(sf, fits["results"], keys, logs)
            for name, why in skipped:
                _say(f"left out {name}: {why}")
            if len(ids) < 3:
                raise UserError(f"{path}: only {len(ids)} subject(s) could be fitted; a "
                                "population needs at least 3")
            covs = study.covariates_of({s: sf.subjects[s] for s in ids})
            cov_arrays = {c: np.array([v[s] for s in ids]) for c, v in covs.items()}
            P = pop.fit_population(Y, C, keys, cov_arrays, n_boot=a.bootstrap, seed=a.seed,
                                   logs=logs)
            _say(f"stage 2: population of {len(ids)} subjects")
            lj = study.loso_jobs(sf, cfg, ids, Y, C, keys, covs, P)
            lres = _batch(lj, out / "loso", a, client, "leave-one-subject-out predictions")
        except KeyboardInterrupt:
            _say(f"interrupted; finished runs are cached in {out}/fits and {out}/loso: run "
                 "the same command again to resume")
            return 130
    doc = {"method": pop.METHOD, "n_subjects": len(ids), "n_records": len(jobs),
           "synthetic": synthetic, "provenance": sf.provenance, "subjects_file": str(path),
           "config": str(a.config), "level": pop.LEVEL}
    pdoc = study.population_doc(P, ids, Y, C, keys, units, covs)
    for sid in ids:
        pdoc["subjects"][sid].update(details[sid])
    doc.update(pdoc)
    doc["anthropometry"] = study.anthropometry_doc(sf, ids)
    doc["loso"] = study.loso_doc(lres["results"])
    doc["left_out"] = [{"name": n, "reason": r} for n, r in skipped]
    _write_typical(out / "typical.yaml", cfg, doc, sf, ids, keys, units, path)
    _write_subjects_csv(out / "subjects.csv", sf, ids, doc, keys, units)
    figs = _figures(doc, keys, units, out)
    doc["elapsed_s"] = round(time.perf_counter() - t0, 3)
    doc["outputs"] = {"population": str(out / "population.json"),
                      "subjects": str(out / "subjects.csv"),
                      "typical": str(out / "typical.yaml"), "figures": figs}
    (out / "population.json").write_text(json.dumps(doc, indent=2) + "\n")
    if a.json:
        print(json.dumps(doc, indent=2))
    else:
        _print_summary(doc, keys, units)
    return 0


def _write_typical(dest, cfg, doc, sf, ids, keys, units, path):
    """typical.yaml: the config with the population's typical values and segments."""
    from .. import config
    from ..analysis import population_study as study
    typical = study.typical_segments(doc["anthropometry"],
                                     [sf.subjects[s].segments for s in ids])
    tcfg = study.with_values(cfg, {k: doc["parameters"][k]["mean"] for k in keys}, typical)
    label = "SYNTHETIC cohort: " if doc["synthetic"] else ""
    config.dump(tcfg, dest, header=(
        f"{label}the population-mean ('typical aircrew') model of {len(ids)} subjects "
        f"({path.name}), atb-neck population\n"
        + "".join(f"{k}: geometric mean {doc['parameters'][k]['mean']:.6g} "
                  f"{units[k]} (between-subject SD of ln {doc['parameters'][k]['sd']:.3f})\n"
                  for k in keys)
        + "segments: L7's scaled to the subjects' geometric-mean stature and mass"
        + (f"\n{sf.provenance}" if sf.provenance else "")))


def _write_subjects_csv(path, sf, ids, doc, keys, units):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["subject", "height_m", "mass_kg", "records", "birge_ratio", "on_bound"]
                   + [c for k in keys for c in (f"{k} [{units[k]}]", f"{k} sigma [{units[k]}]")])
        for sid in ids:
            s, a = doc["subjects"][sid], sf.subjects[sid].anthropometry
            w.writerow([sid, a.get("height_m", ""), a.get("mass_kg", ""), len(s["records"]),
                        f"{s['birge_ratio']:.4g}", " ".join(s["on_bound"])]
                       + [f"{v:.6g}" for k in keys for v in (s[k]["value"], s[k]["sigma"])])


def _short(key, keys=()):
    """The parameter's name, or effect.parameter where another key shares the name (two
    pitch joints' S1)."""
    name = key.rsplit(".", 1)[1]
    if sum(k.rsplit(".", 1)[1] == name for k in keys) > 1:
        return ".".join(key.split(".")[-2:])
    return name


def estimates_figure(doc, keys, units):
    """Subject estimates over the population: per parameter the band 95 % of subjects lie in,
    the typical value and its 95 % interval (the darker inner band), every band in the
    legend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    tag = " (SYNTHETIC cohort)" if doc["synthetic"] else ""
    ids = list(doc["subjects"])
    fig, axes = plt.subplots(1, len(keys), figsize=(2.9 * len(keys) + 0.5, 3.8), squeeze=False)
    for ax, k in zip(axes[0], keys):
        p = doc["parameters"][k]
        v = np.array([doc["subjects"][s][k]["value"] for s in ids])
        e = np.array([doc["subjects"][s][k]["sigma"] for s in ids]) * 1.959964
        x = np.arange(len(ids))
        ax.axhspan(*p["range95"], color="tab:blue", alpha=0.15, lw=0,
                   label="95 % of subjects (population)")
        ax.axhline(p["mean"], color="tab:blue", lw=1.5, label="typical (geometric mean)"
                   if p.get("scale", "ln") == "ln" else "typical (mean)")
        ax.axhspan(*p["mean_ci95"], color="tab:blue", alpha=0.25, lw=0,
                   label="typical value's 95 % interval")
        ax.errorbar(x, v, yerr=e, fmt="o", color="k", ms=4, capsize=2, label="subject ± 2σ")
        ax.set_xticks(x, ids, rotation=90, fontsize=7)
        ax.set_title(f"{_short(k, keys)} ({units[k]})", fontsize=9)
    axes[0][0].legend(fontsize=6, loc="best")
    fig.suptitle(f"Subject estimates over the population band{tag}", fontsize=10)
    fig.tight_layout()
    return fig


def _figures(doc, keys, units, out) -> list:
    fig = estimates_figure(doc, keys, units)        # selects the Agg backend
    import matplotlib.pyplot as plt
    tag = " (SYNTHETIC cohort)" if doc["synthetic"] else ""
    p1 = out / "population_estimates.png"
    fig.savefig(p1, dpi=110)
    plt.close(fig)
    recs = doc["loso"]["records"]
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    meas = [r["head_fz_peak_measured_G"] for r in recs.values() if
            "head_fz_peak_measured_G" in r]
    for model, mk in (("l7", "s"), ("own", "^"), ("loso", "o")):
        pts = [(r["head_fz_peak_measured_G"], r[model]["head_fz_peak_predicted_G"])
               for r in recs.values() if "head_fz_peak_predicted_G" in r.get(model, {})]
        if pts:
            ax.plot(*zip(*pts), mk, ms=5, alpha=0.8, label=doc["loso"]["models"][model])
    if meas:
        lo, hi = min(meas) - 0.5, max(meas) + 0.5
        ax.plot([lo, hi], [lo, hi], "k:", lw=1)
    ax.set_xlabel("measured head z peak (G, gravity removed)")
    ax.set_ylabel("predicted head z peak (G, gravity removed)")
    ax.set_title(f"Predicted vs measured peaks per record{tag}", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    p2 = out / "population_peaks.png"
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    return [str(p1), str(p2)]


PARAM_HEADER = ("parameter", "typical", "typical: 95 % interval", "spread: SD of ln",
                "spread: 95 % interval", "CV", "covariate")


def _signed(doc, keys) -> bool:
    return any(doc["parameters"][k].get("scale") == "linear" for k in keys)


def param_header(doc, keys) -> tuple:
    """PARAM_HEADER; with a signed parameter (its SD in its unit) the spread is "SD"."""
    if not _signed(doc, keys):
        return PARAM_HEADER
    return PARAM_HEADER[:3] + ("spread: SD (of ln, or in unit)",) + PARAM_HEADER[4:]


def param_rows(doc, keys, units) -> list:
    """The population table's rows (PARAM_HEADER): each interval beside what it is of."""
    rows = []
    for k in keys:
        p, u = doc["parameters"][k], ("[1]" if units[k] in ("", "1") else units[k])
        su = "[1]" if p.get("scale", "ln") == "ln" else u
        rows.append((k, f"{p['mean']:.4g} {u}",
                     f"[{p['mean_ci95'][0]:.4g}, {p['mean_ci95'][1]:.4g}] {u}",
                     f"{p['sd']:.3f} {su}", f"[{p['sd_ci95'][0]:.3f}, {p['sd_ci95'][1]:.3f}]",
                     "—" if p["cv"] is None else f"{p['cv'] * 100:.0f} %",
                     p["covariate"] or "none"))
    return rows


def _print_summary(doc, keys, units):
    if doc["synthetic"]:
        print(f"SYNTHETIC cohort: {doc['provenance']}")
    print(f"Population of {doc['n_subjects']} subjects ({doc['n_records']} records): "
          "'typical aircrew' = the geometric mean, spread = the between-subject SD of "
          "ln(value)" + ("; a signed parameter (θ0): its mean and SD as they are"
                         if _signed(doc, keys) else "") + "; 95 % intervals of each")
    for line in fmt.table(param_rows(doc, keys, units), header=param_header(doc, keys)):
        print(line)
    corr = doc["correlation"]
    pairs = [(a, b) for i, a in enumerate(keys) for b in keys[i + 1:]]
    txt = ", ".join(f"{_short(a, keys)}–{_short(b, keys)} "
                    + ("n/a" if corr[a][b]["r"] is None else
                       f"{corr[a][b]['r']:+.2f} [{corr[a][b]['ci95'][0]:+.2f}, "
                       f"{corr[a][b]['ci95'][1]:+.2f}]") for a, b in pairs)
    scale = "ln scale, the value for θ0" if _signed(doc, keys) else "ln scale"
    print(f"  correlation ({scale}, GTS EM, bootstrap 95 %): {txt}")
    s = doc["loso"]["summary"]
    print("Leave-one-subject-out: head z error over −20..300 ms, G (median / max over records)")
    for m in ("loso", "own", "l7"):
        v = s[m]
        if v["records"]:
            print(f"  {v['title']:66s} RMS {v['head_fz_rms_G_median']:.3f} / "
                  f"{v['head_fz_rms_G_max']:.3f} G, |peak error| "
                  f"{v['head_fz_peak_abs_error_G_median']:.3f} / "
                  f"{v['head_fz_peak_abs_error_G_max']:.3f} G")
    for lo in doc["left_out"]:
        print(f"  left out {lo['name']}: {lo['reason']}")
    o = doc["outputs"]
    print(f"wrote {o['population']}, {o['subjects']}, {o['typical']}, "
          + ", ".join(o["figures"]) + f" in {doc['elapsed_s']:.1f} s")


def add_commands(sub) -> None:
    s = sub.add_parser("population", help="population model of many subjects: per-subject "
                       "fits, 'typical aircrew' mean and between-subject spread, "
                       "leave-one-subject-out check",
                       description="Fits every record a subjects file lists (batch engine), "
                       "combines each subject's records, then a two-stage population model on "
                       "ln(value): geometric mean (the typical subject, in the parameter's "
                       "unit) and between-subject SD of ln (≈ CV) with 95 %% intervals, so "
                       "that estimation error is not counted as spread. Writes "
                       "DIR/population.json, DIR/subjects.csv, DIR/typical.yaml (a params "
                       "file for the node and every command) and PNGs.")
    s.add_argument("--subjects", required=True, metavar="FILE",
                   help="subjects file (.yaml); its records are the data")
    opt.add_config(s, what=opt.CONFIG_HELP + ": the model every subject is fitted with")
    s.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="output directory: population.json, subjects.csv, typical.yaml, "
                        "plots, and the fits' cache (fits/, loso/)")
    s.add_argument("--params", nargs="+", metavar="KEY",
                   help="parameters to fit per subject, e.g. effects.slip_joint.k1 (N/m) "
                        "(default: k1 N/m, k2 N/m², c1 N·s/m, and seat_coupling omega rad/s, "
                        "zeta 1 when enabled)")
    s.add_argument("--bootstrap", type=int, default=200, metavar="N",
                   help="parametric bootstrap replicates [1] for the correlation intervals "
                        "(default 200)")
    s.add_argument("--seed", type=int, default=0, help="bootstrap seed (default 0)")
    opt.add_engine(s, "run the fits")
    opt.add_json(s, opt.JSON_HELP + "; the object is population.json")
    s.set_defaults(func=cmd_population)


# -- atb-neck envelope --population ------------------------------------------------------
def cmd_population_envelope(a) -> int:
    """`atb-neck envelope --population DIR/population.json`: each case over subjects drawn
    from the population; the limit a --fraction of them keep beside the L7-only limit."""
    from ..design import envelope as env
    from ..design import population_envelope as penv
    t0 = time.perf_counter()
    src, doc, cfg_path, cfg = _read_population_args(a)
    out = Path(a.output)
    if out.exists() and any(out.iterdir()):
        raise UserError(f"{out}: exists and is not empty; refusing to overwrite")
    pm = penv.load_population(doc, cfg.spec, str(src))
    base = env.base_spec(cfg.spec)
    from ..design import frames
    frame = frames.check_frame(a.cg_frame)
    oc_cg = base.segments.oc_to_head_cg
    dm = env.parse_grid(a.mass, "--mass")
    dx, dz = frames.grid_to_head_cg(frame, env.parse_grid(a.cg_x, "--cg-x"),
                                    env.parse_grid(a.cg_z, "--cg-z"), oc_cg)
    from ..model.effects import REGISTRY
    for vals, name, flag in ((dm, "dm", "--mass"), (dx, "dx", "--cg-x"), (dz, "dz", "--cg-z")):
        p = REGISTRY["helmet_mass"].param(name)
        opt.check_range(vals, p.lower, p.upper, flag, p.unit)
    if a.drive_bag:
        topic = a.drive or cfg.drive_topic
        drives = [env.bag_drive(a.drive_bag, topic, rotating=cfg.drive_rotation)]
    else:
        drives = [env.parse_pulse(p) for p in (a.pulse or ["10"])]
    joint = env.posture_joint(base, a.posture_joint)
    posture = [math.degrees(base.effects[joint]["theta0"])] if joint else [0.0]
    cases = env.make_cases(dm, dx, dz, posture, len(drives))
    subjects = penv.draw_subjects(pm, a.population_subjects, a.seed)
    label = "SYNTHETIC cohort's population" if pm.synthetic else "population"
    print(f"envelope: {len(cases)} cases × {len(subjects)} subjects drawn from the {label} "
          f"({src}) + {_own_words(cfg.spec.segments)}", file=sys.stderr, flush=True)
    from ..design.sweep import Sweep, run as run_sweep
    l7_rows, _ = run_sweep(Sweep(base, cases, drives, joint, cfg.tolerance_set), a.jobs)
    sweep = penv.PopulationSweep(base, subjects, cases, drives, joint, cfg.tolerance_set)
    rows = penv.run(sweep, a.jobs, fmt.RunsProgress("envelope --population"))
    out.mkdir(parents=True, exist_ok=True)
    lines = _limit_lines(rows, l7_rows, a.fraction)
    for ln in lines:
        ln["cg_x_m"], ln["cg_z_m"] = (round(float(v), 12) + 0.0 for v in frames.from_head_cg(
            frame, ln["dx_m"], ln["dz_m"], oc_cg))
    _write_cases_csv(out / "population_cases.csv", rows, subjects)
    res = {"population": str(src), "config": str(cfg_path), "synthetic": pm.synthetic,
           "provenance": pm.provenance, "fraction": a.fraction,
           "subjects_drawn": len(subjects), "seed": a.seed,
           "drawn_from": "ln stature, ln mass ~ N(the fitted subjects' mean, cov); ln θ ~ "
                         "N(population ln-mean + covariate slopes, D R D), redrawn outside "
                         "the physiological bounds",
           "limit_rule": f"the added mass at which {a.fraction * 100:g} % of the drawn "
                         "subjects keep every margin: the (1 − fraction) quantile of the "
                         "subjects' own limits (envelope's rule per subject)",
           "grid": {"dm_kg": list(map(float, dm)), "dx_m": list(map(float, dx)),
                    "dz_m": list(map(float, dz))},
           "drives": [d.describe() for d in drives], "limits": lines,
           "cg_frame": {"name": frame, "means": frames.DESCRIBE[frame]},
           "config_alone": _own_words(cfg.spec.segments),
           "guidance": penv.guidance_of(lines, oc_cg, cfg.spec.segments),
           "elapsed_s": round(time.perf_counter() - t0, 3)}
    (out / "population_envelope.json").write_text(json.dumps(res, indent=2) + "\n")
    from ..design.plots import hsm_figure
    res["figures"] = [str(hsm_figure(res, out / "helmet_guidance_tragion.png"))]
    if a.json:
        print(json.dumps(res, indent=2))
        return 0
    _print_envelope(res, pm, len(subjects), out)
    return 0


def _own_words(segments) -> str:
    """What the config's own model is called beside the population: L7's (its segments are
    the thesis's subject's) or the config's."""
    from ..design.guidance import carries_l7_helmet
    return "L7's model" if carries_l7_helmet(segments) else "the config's own model"


def _read_population_args(a):
    """(path, document, config path, config) of envelope --population; UserError on a bad
    file or option."""
    from .. import config
    src = Path(a.population)
    try:
        doc = json.loads(src.read_text())
    except (OSError, ValueError) as e:
        raise UserError(f"--population {src}: not a readable JSON file ({e})") from None
    if not isinstance(doc, dict):
        raise UserError(f"--population {src}: not a population file (write one with "
                        "atb-neck population)")
    cfg_path = a.config or doc.get("config")
    if not cfg_path:
        raise UserError("--population: give --config (the population file names none)")
    cfg = config.load(cfg_path)
    if not 0.5 <= a.fraction < 1.0:
        raise UserError(f"--fraction {a.fraction:g}: a fraction of the population in "
                        "[0.5, 1), e.g. 0.95")
    if a.population_subjects < 10:
        raise UserError(f"--population-subjects {a.population_subjects}: need ≥ 10 drawn "
                        "subjects")
    if a.jobs is not None and a.jobs < 1:
        raise UserError("--jobs needs ≥ 1 worker")
    return src, doc, cfg_path, cfg


def _write_cases_csv(path, rows, subjects):
    from ..design import envelope as env
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["subject", "height_m", "mass_kg"] + list(env.COLUMNS))
        for r in rows:
            size = subjects[r["subject"]][0]
            w.writerow([r["subject"], size.get("height_m", ""), size.get("mass_kg", "")]
                       + [format(r[c], ".10g") if isinstance(r[c], float) else r[c]
                          for c in env.COLUMNS])


def _limit_lines(rows, l7_rows, fraction) -> list:
    """Per criteria set and limit line: the population's limit beside L7's alone."""
    from ..design import envelope as env
    from ..design import population_envelope as penv
    lines = []
    for crit_name, crit in (("every_margin", env.CRITERIA), ("neck_only", env.NECK)):
        l7c = {(lim["drive"], lim["posture_deg"], lim["dx_m"], lim["dz_m"]): lim
               for lim in env.limits(l7_rows, 1.0, "u_{}", crit)}
        for line, lims in penv.subject_limits(rows, crit).items():
            lines.append({"criteria": crit_name, "drive": line[0], "posture_deg": line[1],
                          "dx_m": line[2], "dz_m": line[3],
                          "population": penv.population_limit(lims, fraction),
                          "l7_only": {k: l7c[line][k] for k in
                                      ("dm_limit_kg", "beyond_grid", "limited_by")}})
    return lines


def _print_envelope(res, pm, n_subjects, out):
    if pm.synthetic:
        print(f"SYNTHETIC cohort: {pm.provenance}")
    print(f"Helmet limit for the population: largest added mass at which "
          f"{res['fraction'] * 100:g} % of {n_subjects} drawn subjects keep every margin, "
          f"beside {res['config_alone']}")
    lightest = min(res["grid"]["dm_kg"])
    alone = "L7 only" if res["config_alone"] == "L7's model" else "the config alone"
    for ln in res["limits"]:
        p = ln["population"]
        own = p["subject_limits_kg"]
        spread = "" if own["min"] == own["max"] else \
            f"; subjects' own limits {_kg(own['min'])} .. {_kg(own['max'])}"
        frame = res["cg_frame"]["name"]
        where = (f"dx {ln['dx_m'] * 100:5.2f} cm  dz {ln['dz_m'] * 100:5.2f} cm"
                 if frame == "head_cg" else f"cg ({frame}) x {ln['cg_x_m'] * 100:5.2f} cm  z "
                 f"{ln['cg_z_m'] * 100:5.2f} cm")
        print(f"  {ln['criteria']:12s} {ln['drive']:12s} {where}: population "
              f"{population_limit_text(p, lightest)}"
              f"{spread}; {alone} {l7_limit_text(ln['l7_only'], lightest)}")
    for who, doc in res["guidance"].items():
        for name, g in doc.items():
            print(f"  {who} vs {name}: " + (g.get("where") or g["verdict"])
                  + ("" if g["verified"] else " (guide unverified)"))
    print(f"wrote {out / 'population_envelope.json'}, {out / 'population_cases.csv'}, "
          + ", ".join(res.get("figures", [])) + f" in {res['elapsed_s']:.1f} s")


def _criteria_words(counts: dict) -> str:
    """{criterion: subjects} as "upper-neck moment for 15 and peak Nij for 5" (most first);
    one criterion alone is named without its count."""
    from ..design.envelope import CRITERION_WORDS
    parts = [f"{CRITERION_WORDS.get(c, c)} for {n}"
             for c, n in sorted(counts.items(), key=lambda cn: -cn[1])]
    if len(parts) == 1:
        return parts[0].rsplit(" for ", 1)[0]
    return ", ".join(parts[:-1]) + " and " + parts[-1]


def population_limit_text(p, lightest_kg) -> str:
    """The population's limit with its cause: what limits the subjects (how many each), or
    that even the lightest helmet fails, for how many, on which criterion."""
    n = p["subjects"]
    if p["dm_limit_kg"] is None:
        return (f"none: even the lightest helmet (+{lightest_kg:.2f} kg) fails for "
                f"{p['failing_lightest']} of {n} subjects, on "
                f"{_criteria_words(p.get('failing_lightest_by') or p['limited_by'])}")
    if p["beyond_grid"]:
        return f"≥ {p['dm_limit_kg']:.2f} kg ({p['passing_whole_grid']} of {n} subjects " \
               "pass the whole grid)"
    limited = sum(p["limited_by"].values())
    return (f"{p['dm_limit_kg']:.2f} kg, limited by {_criteria_words(p['limited_by'])} "
            f"({limited} of {n} subjects reach a limit on the grid)")


def l7_limit_text(d, lightest_kg) -> str:
    """L7's own limit with its cause (the criterion that limits, or fails the lightest)."""
    from ..design.envelope import CRITERION_WORDS
    why = CRITERION_WORDS.get(d["limited_by"], d["limited_by"])
    if d["dm_limit_kg"] is None:
        return f"none: even the lightest helmet (+{lightest_kg:.2f} kg) fails, on {why}"
    if d["beyond_grid"]:
        return f"≥ {d['dm_limit_kg']:.2f} kg (passes the whole grid)"
    return f"{d['dm_limit_kg']:.2f} kg, limited by {why}"


def _kg(v):
    return {"beyond_grid": "beyond the grid", "fails_lightest": "none"}.get(v) or f"{v:.2f} kg"
