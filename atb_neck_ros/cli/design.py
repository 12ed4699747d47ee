"""`atb-neck envelope`: the helmet design envelope (docs/design.md §9.2) over a config's model."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

from ..errors import UserError
from . import format as fmt
from . import options as opt


def _floats(text, what, n=None):
    try:
        vals = [float(v) for v in str(text).split(",")]
    except ValueError:
        raise UserError(f"{what} {text!r}: expected comma-separated numbers") from None
    if n is not None and len(vals) != n:
        raise UserError(f"{what} {text!r}: expected {n} comma-separated numbers")
    return vals


def _write_csv(path, rows, columns):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in rows:
            w.writerow([format(r[c], ".10g") if isinstance(r[c], float) else r[c]
                        for c in columns])


def cmd_envelope(a) -> int:
    from .. import config
    from ..design import envelope as env
    from ..design import frames
    from ..design.plots import envelope_figures, guidance_figures
    from ..design.sweep import Sweep, run
    from ..injury.risk import parse_risk, risk_functions
    if a.population:                    # subjects drawn from a population (cli/population.py)
        from .population_envelope import cmd_population_envelope
        return cmd_population_envelope(a)
    if not a.config:
        raise UserError("envelope: give --config CFG (or --population DIR/population.json)")
    cfg = config.load(a.config)
    frame = frames.check_frame(a.cg_frame)
    risk_p = parse_risk(a.risk) if a.risk is not None else None
    curve = risk_functions()[a.risk_curve]
    out = Path(a.output)
    if out.exists() and any(out.iterdir()):
        raise UserError(f"{out}: exists and is not empty; refusing to overwrite")
    base = env.base_spec(cfg.spec)
    oc_cg = base.segments.oc_to_head_cg        # the head CG from the OC: frames' anchor
    dm, cg_x, cg_z, dx, dz = _grid(a, frame, oc_cg)
    if not a.safety >= 1.0:
        raise UserError(f"--safety {a.safety:g}: a safety factor is ≥ 1")
    if a.samples < 2 or (a.jobs is not None and a.jobs < 1):
        raise UserError("--samples needs ≥ 2 draws and --jobs ≥ 1 worker")
    joint, posture = _posture(a, base)
    drives = _drives(a, cfg)
    helmet = _helmet(a, frame, oc_cg)
    fitcov, overrides = _from_fit(a, base)
    cases = env.make_cases(dm, dx, dz, posture, len(drives))
    if helmet is not None:
        h_cases = [env.Case(helmet[0], helmet[1], helmet[2], p, d)
                   for d in range(len(drives)) for p in posture]
    else:
        h_cases = []
    sweep = Sweep(base, cases + h_cases, drives, joint, cfg.tolerance_set, overrides)
    print(f"envelope: {len(cases)} grid cases ({len(dm)} masses × {len(dx)} CG-x × {len(dz)} "
          f"CG-z × {len(posture)} postures × {len(drives)} drives)"
          + (f" + {len(h_cases)} helmet cases" if h_cases else "")
          + (f", each nominal + {len(overrides)} fit samples" if overrides else "")
          + f" = {sweep.n_jobs} runs", file=sys.stderr)
    t0 = time.perf_counter()
    rows, sample_rows = run(sweep, a.jobs, fmt.RunsProgress("envelope"))
    elapsed = time.perf_counter() - t0
    rows, h_rows = rows[:len(cases)], rows[len(cases):]
    for r in rows + h_rows:
        r["cg_frame"] = frame
        r["cg_x_m"], r["cg_z_m"] = (round(float(v), 12) + 0.0 for v in frames.from_head_cg(
            frame, r["dx_m"], r["dz_m"], oc_cg))
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(out / "cases.csv", rows, env.COLUMNS + env.FIELD_COLUMNS + env.FRAME_COLUMNS)
    lims = env.limits(rows)
    _variants(lims, rows, a.safety, "u_{}", "")
    for lim in lims:
        lim["cg_x_m"], lim["cg_z_m"] = (round(float(v), 12) + 0.0 for v in frames.from_head_cg(
            frame, lim["dx_m"], lim["dz_m"], oc_cg))
    risk_doc = _risk_limit(lims, rows, curve, risk_p) if risk_p is not None else None
    doc = _envelope_doc(a, cfg, joint, (dm, dx, dz, posture), drives, frame, (cg_x, cg_z),
                        oc_cg, lims, rows, elapsed)
    if fitcov is not None:
        _add_confidence(doc, a, fitcov, overrides, rows, sample_rows[:len(cases)], lims, out)
    if helmet is not None:
        _add_helmet(doc, helmet, h_rows, a.safety)
    if risk_doc is not None:
        doc["risk"]["limit"] = risk_doc
    doc["guidance"] = _guidance(lims, oc_cg, cfg.spec.effects.get("helmet_mass"),
                                cfg.spec.segments)
    prov = {d.provenance for d in drives if d.provenance}
    if prov:
        doc["provenance"] = sorted(prov)
    (out / "envelope.json").write_text(json.dumps(doc, indent=2) + "\n")
    figs = envelope_figures(rows, lims, out, helmet, a.safety, doc["drives"], frame)
    figs += guidance_figures(doc["guidance"], out, frame)
    if a.json:
        print(json.dumps(doc, indent=2))
        return 0
    _print_summary(doc, lims, out, figs, len(cases), elapsed, sweep.n_jobs)
    return 0


def _envelope_doc(a, cfg, joint, grid, drives, frame, cg_grid, oc_cg, lims, rows,
                  elapsed) -> dict:
    """envelope.json's body: the inputs, the criteria, the frame, the limits and per case
    the upper-neck peaks the margins do not show."""
    from ..design import frames
    from ..injury.risk import risk_functions
    dm, dx, dz, posture = grid
    cg_x, cg_z = cg_grid
    return {
        "config": str(a.config), "tolerance_set": cfg.tolerance_set, "safety_factor": a.safety,
        "posture_joint": joint,
        "baseline_helmet_mass": cfg.spec.effects.get("helmet_mass"),
        "grid": {"dm_kg": list(map(float, dm)), "dx_m": list(map(float, dx)),
                 "dz_m": list(map(float, dz)), "posture_deg": list(map(float, posture))},
        "drives": [d.describe() for d in drives],
        "criteria": "every margin >= 0: axial, moment (upper neck, the loaded direction), "
                    "1 - Nij, DRI; with safety S: every load <= limit / S",
        "cg_frame": {"name": frame, "means": frames.DESCRIBE[frame],
                     "head_cg_in_frame_m": list(frames.from_head_cg(frame, 0.0, 0.0, oc_cg)),
                     "grid_x_m": list(map(float, cg_x)), "grid_z_m": list(map(float, cg_z))},
        "brinkley": {"level": a.brinkley_level,
                     "margin_beta": "1 - beta at that level (injury/brinkley.py; the seat "
                                    "pulse's, the same for every helmet; not in the pass "
                                    "criterion: several of its limits are unverified)",
                     "beta": {d.name: d.beta for d in drives}},
        "risk": {"columns": {f"risk_{n}": {"title": f.title, "source": f.source,
                                           "verified": f.verified}
                             for n, f in risk_functions().items()}},
        "limits": lims, "elapsed_s": round(elapsed, 3),
        # per cases.csv row, in its order: peaks the table's margins do not show
        "upper_neck": [{k: r[k] for k in ("my_flexion_peak_Nm", "my_extension_peak_Nm",
                                          "initial_head_pitch_deg")} for r in rows],
    }


def _add_confidence(doc, a, fitcov, overrides, rows, sample_rows, lims, out) -> None:
    """confidence.csv and the envelope's ``confidence``: each grid case's 5th-percentile
    margins over the fit's draws, and the limits they give."""
    from ..design import envelope as env
    conf = [env.confidence_row(sr) for sr in sample_rows]
    crow = [{**{c: r[c] for c in env.COLUMNS[:5]}, **c_} for r, c_ in zip(rows, conf)]
    cols = list(env.COLUMNS[:5]) + [f"{m}_p05" for m in env.MARGINS] + ["n_samples"]
    _write_csv(out / "confidence.csv", crow, cols)
    _variants(lims, crow, a.safety, "u_{}_p95", "p05")
    doc["confidence"] = {"from_fit": str(a.from_fit), "parameters": list(fitcov.names),
                         "samples": len(overrides), "seed": a.seed,
                         "quantile": "5th percentile of each margin over the fit's "
                                     "multivariate normal, rejected outside the "
                                     "physiological bounds"}


def _add_helmet(doc, helmet, h_rows, safety) -> None:
    """The envelope's ``helmet``: whether --helmet is safe, per drive and posture."""
    from ..design import envelope as env
    hc = []
    for r in h_rows:
        worst = max(r[f"u_{c}"] for c in env.CRITERIA)
        hc.append({**{c: r[c] for c in env.COLUMNS}, "safe": worst <= 1.0,
                   "safe_with_safety": worst <= 1.0 / safety,
                   "limiting": env.limiting_words(r, env.CRITERIA)})
    doc["helmet"] = {"dm_kg": helmet[0], "dx_m": helmet[1], "dz_m": helmet[2], "cases": hc}


def _grid(a, frame, oc_cg) -> tuple:
    """(dm, cg_x, cg_z, dx, dz): the grid in --cg-frame and as the helmet_mass effect takes
    it (offsets from the head CG), each inside the effect's bounds."""
    from ..design import envelope as env
    from ..design import frames
    from ..model.effects import REGISTRY
    hm = REGISTRY["helmet_mass"]
    dm = env.parse_grid(a.mass, "--mass")
    cg_x = env.parse_grid(a.cg_x, "--cg-x")
    cg_z = env.parse_grid(a.cg_z, "--cg-z")
    dx, dz = frames.grid_to_head_cg(frame, cg_x, cg_z, oc_cg)
    for vals, name, flag in ((dm, "dm", "--mass"), (dx, "dx", "--cg-x"), (dz, "dz", "--cg-z")):
        p = hm.param(name)
        what = flag if frame == "head_cg" or name == "dm" else \
            f"{flag} (as an offset from the head CG)"
        opt.check_range(vals, p.lower, p.upper, what, p.unit)
    return dm, cg_x, cg_z, dx, dz


def _posture(a, base) -> tuple:
    """(the pitch joint whose θ0 is the posture, postures in deg)."""
    from ..design import envelope as env
    joint = env.posture_joint(base, a.posture_joint)
    if a.posture is None:
        return joint, [math.degrees(base.effects[joint]["theta0"])] if joint else [0.0]
    posture = env.parse_grid(a.posture, "--posture")
    if joint is None and any(p != 0.0 for p in posture):
        raise UserError("--posture: needs neck_pitch or head_pitch enabled in the config "
                        "(a posture is a pitch joint's resting angle θ0)")
    opt.check_range(posture, -math.degrees(0.5), math.degrees(0.5), "--posture", "deg")
    return joint, posture


def _drives(a, cfg) -> list:
    """The drives: --pulse shapes or a bag's drive (scaled), with the Brinkley level."""
    from ..design import envelope as env
    if bool(a.pulse) == bool(a.drive_bag):
        raise UserError("give the drives: --pulse PEAK_G[,RISE,FALL] (repeatable) or "
                        "--drive-bag BAG [--scale G,...]")
    if a.scale and not a.drive_bag:
        raise UserError("--scale goes with --drive-bag")
    if a.pulse:
        drives = [env.parse_pulse(p) for p in a.pulse]
    else:
        topic = a.drive or cfg.drive_topic
        scales = _floats(a.scale, "--scale") if a.scale else [None]
        drives = [env.bag_drive(a.drive_bag, topic, s, cfg.drive_rotation) for s in scales]
        from .. import bagio
        from ..analysis.evaluation.unmeasured import gaps
        for g in gaps(bagio.read_bag(a.drive_bag, topics={topic}), topic):
            if g.axis.startswith(f"{topic} "):       # the drive's own axis, not the head's
                print(f"envelope: note: {a.drive_bag} has no {g.axis} (written as 0): the "
                      f"envelope is for its pulse without a fore-aft component",
                      file=sys.stderr)
    if len({d.name for d in drives}) != len(drives):
        raise UserError("the same drive is given twice")
    return [dataclasses.replace(d, beta_level=a.brinkley_level) for d in drives]


def _helmet(a, frame, oc_cg):
    """--helmet DM,X,Z as [dm, dx, dz] from the head CG (None without it)."""
    from ..design import frames
    from ..model.effects import REGISTRY
    if not a.helmet:
        return None
    helmet = _floats(a.helmet, "--helmet", 3)
    helmet[1], helmet[2] = (float(v) for v in frames.to_head_cg(frame, helmet[1],
                                                                  helmet[2], oc_cg))
    for v, name in zip(helmet, ("dm", "dx", "dz")):
        p = REGISTRY["helmet_mass"].param(name)
        opt.check_range([v], p.lower, p.upper, f"--helmet {name}", p.unit)
    return helmet


def _from_fit(a, base) -> tuple:
    """(the fit's covariance, its parameter draws as overrides) of --from-fit, or (None, ())."""
    from ..design import envelope as env
    if not a.from_fit:
        return None, ()
    try:
        doc = json.loads(Path(a.from_fit).read_text())
    except (OSError, ValueError) as e:
        raise UserError(f"{a.from_fit}: not a readable JSON file ({e})") from None
    fitcov = env.load_fit(doc, base, a.from_fit)
    xs = env.sample_params(fitcov.values, fitcov.cov, fitcov.lower, fitcov.upper,
                           a.samples, a.seed)
    return fitcov, tuple(fitcov.overrides(x) for x in xs)


def _risk_limit(lims, rows, curve, p) -> dict:
    """The envelope limit at an injury risk p of ``curve`` (injury/risk.py): the largest
    added mass whose peak Nij keeps P(injury) ≤ p, per limit line (``at_risk``)."""
    from ..design import envelope as env
    nij_p = curve.value_at(p)
    doc = {"curve": curve.name, "title": curve.title, "source": curve.source,
           "verified": curve.verified, "probability": p, "nij_at_risk": nij_p}
    if nij_p <= 0.0:
        doc["note"] = (f"the curve gives {curve.probability(0.0) * 100:.1f} % at Nij = 0: no "
                       f"peak Nij meets {p * 100:g} %")
    for r in rows:
        r["u_risk"] = r["nij_peak"] / nij_p if nij_p > 0.0 else math.inf
    keys = ("dm_max_grid_kg", "dm_limit_kg", "beyond_grid", "limited_by")
    for lim, v in zip(lims, env.limits(rows, 1.0, "u_{}", ("risk",))):
        lim["at_risk"] = {k: v[k] for k in keys}
    return doc


def _guidance(lims, oc_cg, own_helmet, segments) -> dict:
    """Each published guide (design/guidance.yaml) against the neck-only limit lines."""
    from ..design import guidance
    own = None if own_helmet is None else (own_helmet["dm"], own_helmet["dx"], own_helmet["dz"])
    l7 = guidance.carries_l7_helmet(segments)
    return {name: guidance.compare(g, lims, oc_cg, own, l7_helmet=l7)
            for name, g in guidance.guides().items()}


def _variants(lims, rows, safety, key, prefix):
    """Add to each limit line the variants: with the safety factor, neck criteria only
    (without the seat's DRI), both; ``prefix`` "p05" for the fit-sample quantiles."""
    from ..design import envelope as env
    keys = ("dm_max_grid_kg", "dm_limit_kg", "beyond_grid", "limited_by")
    for name, s, crit in (("", 1.0, env.CRITERIA), ("with_safety", safety, env.CRITERIA),
                          ("neck_only", 1.0, env.NECK),
                          ("neck_only_with_safety", safety, env.NECK)):
        label = "_".join(x for x in (prefix, name) if x)
        if not label:
            continue
        for lim, v in zip(lims, env.limits(rows, s, key, crit)):
            lim[label] = {k: v[k] for k in keys}


def _print_summary(doc, lims, out, figs, n, elapsed, runs):
    n_h = len(doc.get("helmet", {}).get("cases", []))
    print(f"{n} grid cases" + (f" + {n_h} helmet cases" if n_h else "")
          + f" ({runs} runs) in {elapsed:.1f} s; largest added mass with every margin ≥ 0"
          + (f" (safety {doc['safety_factor']:g} in brackets)" if doc["safety_factor"] != 1
             else "") + (", 5th percentile after /" if "confidence" in doc else "") + ":")

    def limit(d):
        if d["dm_limit_kg"] is None:
            return "none" + (f" ({d['limited_by']})" if d["limited_by"] else "")
        return (f"≥ {d['dm_limit_kg']:.2f} kg" if d["beyond_grid"]
                else f"{d['dm_limit_kg']:.2f} kg ({d['limited_by']})")
    for lim in lims[:40]:
        s, neck = limit(lim), limit(lim["neck_only"])
        if doc["safety_factor"] != 1:
            s += f" [{limit(lim['with_safety'])}]"
            neck += f" [{limit(lim['neck_only_with_safety'])}]"
        if "p05" in lim:
            s += f" / {limit(lim['p05'])}"
            neck += f" / {limit(lim['p05_neck_only'])}"
        s += f"; neck only {neck}"
        where = (f"dx {lim['dx_m'] * 100:6.2f} cm  dz {lim['dz_m'] * 100:6.2f} cm"
                 if doc["cg_frame"]["name"] == "head_cg" else
                 f"cg ({doc['cg_frame']['name']}) x {lim['cg_x_m'] * 100:6.2f} cm  z "
                 f"{lim['cg_z_m'] * 100:6.2f} cm")
        print(f"  {lim['drive']:18s} posture {lim['posture_deg']:6.1f} deg  {where}: {s}")
    if len(lims) > 40:
        print(f"  ... {len(lims) - 40} more in {out / 'envelope.json'}")
    for h in doc.get("helmet", {}).get("cases", []):
        print(f"  helmet {h['dm_kg']:g} kg at ({h['dx_m'] * 100:g}, {h['dz_m'] * 100:g}) cm, "
              f"{h['drive']}, posture {h['posture_deg']:g} deg: peak Nij {h['nij_peak']:.3f} "
              f"({h['nij_mode']}), axial margin {h['margin_axial_N']:.0f} N: "
              + ("safe" if h["safe"] else "NOT safe") + f" ({h['limiting']})"
              + ("" if doc["safety_factor"] == 1 else
                 f", {'safe' if h['safe_with_safety'] else 'not safe'} with safety "
                 f"{doc['safety_factor']:g}"))
    rl = doc["risk"].get("limit")
    if rl is not None:
        print(f"  at {rl['probability'] * 100:g} % risk ({rl['title']}"
              + ("" if rl["verified"] else ", coefficients unverified")
              + f"): peak Nij ≤ {rl['nij_at_risk']:.3f}" + (f" — {rl['note']}" if "note" in rl
                                                           else ""))
        for lim in lims[:40]:
            v = lim["at_risk"]
            print(f"    {lim['drive']:18s} posture {lim['posture_deg']:6.1f} deg  cg "
                  f"({lim['cg_x_m'] * 100:.2f}, {lim['cg_z_m'] * 100:.2f}) cm "
                  f"({doc['cg_frame']['name']}): "
                  + ("none" if v["dm_limit_kg"] is None else
                     f"{'≥ ' if v['beyond_grid'] else ''}{v['dm_limit_kg']:.2f} kg"))
    for name, g in doc["guidance"].items():
        if "min_model_minus_guidance_kg" in g:
            print(f"  {name} ({g['frame']} frame{'' if g['verified'] else ', unverified'}): "
                  f"model HSM limit − guide {g['min_model_minus_guidance_kg']:+.2f} .. "
                  f"{g['max_model_minus_guidance_kg']:+.2f} kg over {g['compared']} CG "
                  f"points: {g['verdict']}")
        else:
            print(f"  {name}: {g['verdict']}")
    for p in doc.get("provenance", []):
        print(f"note: the drive bag is {p}")
    print(f"wrote {out / 'cases.csv'}, {out / 'envelope.json'}"
          + (f", {out / 'confidence.csv'}" if "confidence" in doc else "")
          + "".join(f", {f}" for f in figs))


def add_commands(sub) -> None:
    s = sub.add_parser("envelope", help="helmet design envelope: safe added mass by CG, "
                                        "posture and drive")
    opt.add_config(s, required=False, what=opt.CONFIG_HELP + "; required unless --population "
                   "names one")
    s.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="output directory: cases.csv, envelope.json, plots")
    s.add_argument("--mass", default="0:3:0.25",
                   help="added mass grid, kg: A:B:STEP, a value or V1,V2,... (default 0:3:0.25)")
    s.add_argument("--cg-x", default="0", help="helmet CG forward, m, from the --cg-frame "
                                              "origin (default 0)")
    s.add_argument("--cg-z", default="0", help="helmet CG up, m, from the --cg-frame origin "
                                              "(default 0)")
    s.add_argument("--cg-frame", default="head_cg", choices=("head_cg", "oc", "tragion"),
                   help="where --cg-x/--cg-z/--helmet and the outputs' cg_x_m, cg_z_m are "
                        "measured from: the head CG (head frame; default), the occipital "
                        "condyle, or the thesis's anatomical origin (ear canals)")
    s.add_argument("--risk", metavar="P", help="also the limit at this injury risk of "
                                               "--risk-curve, e.g. 5%% or 0.05")
    s.add_argument("--risk-curve", default="nij_ais3",
                   choices=("nij_ais2", "nij_ais3", "nij_parr2013_ais2"),
                   help="risk function for --risk (injury/tolerances.yaml; default nij_ais3)")
    s.add_argument("--brinkley-level", default="low", choices=("low", "moderate", "high"),
                   help="Brinkley risk level of the margin_beta column (default low)")
    s.add_argument("--posture", help="initial head/neck angle grid, deg (+ flexion): the "
                                     "posture joint's θ0 (default: the config's); write "
                                     "negative values as --posture=-15,0,15")
    s.add_argument("--posture-joint", choices=("head_pitch", "neck_pitch"),
                   help="pitch joint the posture sets (default head_pitch if enabled)")
    s.add_argument("--pulse", action="append", metavar="PEAK_G[,RISE,FALL]",
                   help="drop pulse: 1 G, 145 ms free fall, haversine of PEAK_G G (gravity "
                        "removed), rise/fall s (default the L7 drop's 0.0758, 0.0811); "
                        "repeatable")
    s.add_argument("--drive-bag", metavar="BAG", help="drive from a bag (the config's "
                                                      "drive_topic, or --drive)")
    s.add_argument("--drive", help="drive topic in --drive-bag")
    s.add_argument("--scale", metavar="G,...", help="with --drive-bag: scale its pulse to "
                                                   "these peaks (G, gravity removed)")
    s.add_argument("--helmet", metavar="DM,DX,DZ", help="a helmet's design point (kg, m, m): "
                                                       "marked on the plots and checked")
    s.add_argument("--from-fit", metavar="FIT.json",
                   help="confidence: sample the parameters of `atb-neck fit --json-out`")
    s.add_argument("--samples", type=int, default=32, help="fit samples per case (default 32)")
    s.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    s.add_argument("--safety", type=float, default=1.0,
                   help="safety factor S ≥ 1: loads ≤ limit / S (default 1)")
    s.add_argument("--jobs", type=int, help="worker processes (default: the machine's cores)")
    s.add_argument("--population", metavar="POPULATION.json",
                   help="each case over subjects drawn from `atb-neck population`'s model: the "
                        "limit a --fraction of them keep, beside the L7-only limit")
    s.add_argument("--fraction", type=float, default=0.95,
                   help="with --population: fraction [1] of the population that must keep "
                        "every margin (default 0.95)")
    s.add_argument("--population-subjects", type=int, default=100, metavar="N",
                   help="with --population: subjects drawn [1] (default 100)")
    opt.add_json(s, opt.JSON_HELP + "; the object is envelope.json (with --population: the "
                    "population envelope's result)")
    s.set_defaults(func=cmd_envelope)
