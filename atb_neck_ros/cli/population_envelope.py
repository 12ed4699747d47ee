"""`atb-neck envelope --population DIR/population.json`: the helmet envelope over subjects
drawn from a population (``atb-neck population``): the limit a fraction of them keep, beside
the config's own limit (design/population_envelope.py)."""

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
