"""`atb-neck population --subjects FILE --config CFG -o DIR`: per-subject fits on the batch
engine, the population model (analysis/cohort/population.py), the leave-one-subject-out check;
writes DIR/population.json, DIR/subjects.csv, DIR/typical.yaml and two PNGs."""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

from . import format as fmt
from . import options as opt
from ..errors import UserError


def _say(msg):
    print(f"population: {msg}", file=sys.stderr, flush=True)


def _batch(jobs, out_dir, a, client, label):
    from ..analysis.cohort import batch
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
    from ..analysis.cohort import population as pop
    from ..analysis.cohort import population_study as study
    from ..analysis.cohort import batch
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
    from ..analysis.cohort import population_study as study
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
