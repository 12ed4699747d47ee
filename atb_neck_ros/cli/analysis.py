"""`atb-neck compare | diagnose | fit | report`: thin shells over atb_neck_ros.analysis."""

from __future__ import annotations

import math
import os
import sys
from dataclasses import replace
from pathlib import Path

from ..errors import UserError
from ..jsondoc import dumps
from . import format as fmt
from . import options as opt


def _run(a, spec=None):
    from .. import config
    from ..analysis.evaluation.runs import run
    cfg = config.load(a.config)
    if getattr(a, "drive", None):
        cfg = replace(cfg, drive_topic=a.drive)
    if getattr(a, "refit", None):
        cfg = replace(cfg, refit=tuple(dict.fromkeys(cfg.refit + config.refit_list(a.refit))))
    return cfg, run(cfg, a.bag, spec=spec)


def _passes(a):
    """The recording's passes when no --config is given (UserError if it has no predictions)."""
    from .. import bagio
    from ..analysis.recordings.recording import HEAD, passes
    if a.drive:
        raise UserError("--drive needs --config (without it the recording's own predictions "
                        "are analysed)")
    bag = bagio.read_bag(a.bag, recorded_order=True)
    if HEAD not in bag.topics:
        raise UserError(f"{a.bag}: no --config and no {HEAD} in the recording: give --config "
                        f"CFG to simulate, or record the node's predicted/* topics")
    return passes(bag)


def _compare_recording(a) -> int:
    from ..analysis.evaluation.channels import display
    from ..analysis.recordings.recording import scores
    cfc = None if a.cfc == 0 else a.cfc
    rows = scores(_passes(a), cfc=cfc,
                  progress=lambda m: print(f"compare: {m}", file=sys.stderr, flush=True))
    if a.json:
        print(dumps({"recording": a.bag, "source": "predicted topics", "passes": rows}))
        return 0
    scored = [r for r in rows if r["compare"] is not None]
    first = (scored or rows)[0]["compare"] or {"window_ms": [0, 300], "channels": {}}
    print(f"compare {a.bag}: its own predicted/* topics vs measured, pass by pass; time from "
          f"{rows[0]['time_reference']}, CFC {f'{cfc:g}' if cfc else 'off'}, window {first['window_ms'][0]:.0f}"
          f"..{first['window_ms'][1]:.0f} ms; RMS of the filtered curves; error/noise: "
          f"unfiltered residual RMS / its pre-impact noise σ")
    if first.get("provenance"):
        print(f"note: this recording is of a bag {first['provenance']}")
    names = list(first["channels"]) or list(rows[0]["rms_over_noise"])
    short = [n.replace("head_", "") for n in names]
    print(f"{'pass':>4s}  {'began':34s} {'samples':>7s} "
          + " ".join(f"{x + ' RMS':>15s}" for x in short) + "  "
          + " ".join(f"{x + '/σ':>7s}" for x in short) + f" {'all/σ':>7s}  effects in force")
    for r in rows:
        lead = f"{r['pass']:4d}  {r['began'][:34]:34s} {r['samples']:7d} "
        label = (r["effects"] or "?") + (f" (after {r['change']})" if r["change"] else "")
        chs = (r["compare"] or {}).get("channels", {})
        rms = " ".join("{:9.4f} {:5s}".format(*display(n, chs[n]["rms"])) if n in chs
                       else f"{'-':>15s}" for n in names)
        over = " ".join(f"{r['rms_over_noise'][n]:7.2f}" if n in r["rms_over_noise"]
                        else f"{'-':>7s}" for n in names)
        comb = r["combined_over_noise"]
        notes = ([] if r["complete"] else ["partial pass"]) + (
            [f"INCOMPLETE: {r['incomplete']}"] if r["incomplete"] else []) + (
            [f"{r['dropped']} drive samples dropped by the node"] if r["dropped"] else []) + (
            [f"filtered metrics not scored: {r['unscored']}"] if r["unscored"] else [])
        print(lead + rms + "  " + over + (f" {comb:7.2f}  " if comb is not None else
                                          f" {'-':>7s}  ") + label
              + (f"  [{'; '.join(notes)}]" if notes else ""))
    print("head_disp is not scored: the predicted topics carry no torso displacement")
    return 0


def cmd_compare(a) -> int:
    from ..analysis.evaluation.channels import display
    from ..analysis.evaluation.compare import compare
    if a.config is None:
        return _compare_recording(a)
    _, r = _run(a)
    c = compare(r, cfc=None if a.cfc == 0 else a.cfc)
    if a.json:
        print(dumps(c))
        return 0
    print(f"compare {c['bag']} with {c['config']} (drive {c['drive_topic']}), time from "
          f"{c['time_reference']}, " + (f"CFC {c['filter']['sae_j211_cfc']:g}"
                                         if c["filter"]["sae_j211_cfc"] else "unfiltered"))
    if c.get("provenance"):
        print(f"note: this bag is {c['provenance']}")
    for g in c.get("unmeasured", []):
        print(f"note: {g['words']} is not in the record: {g['why']}")
    rows = []
    for name, m in c["channels"].items():
        rms, u = display(name, m["rms"])
        pm, _ = display(name, m["peak_measured"])
        pp, _ = display(name, m["peak_predicted"])
        sg = m["sprague_geers"]["C"]
        pct, dt = m["peak_error_pct"], m["peak_time_error_ms"]
        rows.append((name, f"{rms:.3f} {u}", f"{pm:.3f} {u}", f"{pp:.3f} {u}",
                     "n/a" if pct is None else f"{pct:.1f}",
                     "no peak" if dt is None else f"{dt:.1f}",
                     "n/a" if sg is None else f"{sg:.3f}",
                     f"{m['iso18571']['overall']:.3f}", m["iso18571"]["rating"]))
    print("\n".join(fmt.table(rows, ("channel", "RMS", "peak meas", "peak pred", "Δpeak %",
                                     "Δt peak ms", "S&G C", "ISO R", "rating"), indent="")))
    for name, why in c["out_of_scope"].items():
        print(f"{name} out of model scope: {why}")
    print("RMS: of the residual; Δpeak: predicted − measured peak; S&G C: Sprague & Geers "
          "comprehensive error (0 = identical); ISO R: ISO/TS 18571 overall rating (1 = "
          "identical; excellent > 0.94, good > 0.8, fair > 0.58, else poor)")
    print("failure windows (residual above 3× the pre-impact noise floor), by residual energy:")
    for w in c["failure_windows"][:8]:
        print(f"  {w['channel']:10s} {w['t_start']:7.1f} .. {w['t_end']:7.1f} ms")
    _print_record_frame(c.get("record_frame"))
    return 0


def _print_record_frame(rf) -> None:
    """The record-frame block of compare (analysis.evaluation.record_frame), when the record
    has one."""
    if rf is None:
        return
    lo, hi = rf["window_ms"]
    print(f"in the record's frames ({lo:.0f}–{hi:.0f} ms from {rf['time_zero']}, filter "
          f"{rf['filter']}; head acceleration along the sled axes, gravity removed):")
    rows = [(name, m["unit"], f"{m['iso18571']['overall']:.3f}", m["iso18571"]["rating"])
            for name, m in rf["channels"].items()]
    print("\n".join(fmt.table(rows, ("channel", "unit", "ISO R", "rating"), indent="  ")))


def cmd_diagnose(a) -> int:
    from .. import config
    from ..analysis.identification.diagnosis import diagnose, verdict_words
    from ..analysis.identification.results import diagnose_doc
    cfg, r = _run(a)
    d = diagnose(r)
    out = diagnose_doc(r, d)
    if a.write_config:
        v = d["verdict"]
        if v["missing_effect"] is None:
            print(f"diagnose: verdict {verdict_words(v)}, no effect to add; {a.write_config} "
                  "not written", file=sys.stderr)
        else:
            f = d.fits[v["missing_effect"]]
            base = d.fits["baseline"]
            if f.rss >= base.rss:
                print("diagnose: the fit did not improve on the baseline; config not written",
                      file=sys.stderr)
            else:
                config.dump(cfg.with_spec(f.spec), a.write_config,
                            header=f"{cfg.source} + {v['missing_effect']} fitted by atb-neck "
                                   f"diagnose on {a.bag} (confidence {v['confidence']})")
                print(f"diagnose: wrote {a.write_config}", file=sys.stderr)
    if a.json:
        print(dumps(out))
    else:
        print(d.summary())
        _print_signature(d["residual_signature"], d["verdict"].get("greedy_chain") or [])
    return 0


def _print_signature(sig, chain) -> None:
    after = " + ".join(chain) or "nothing added"
    if not sig:
        print(f"residual signature (after {after}): none — the residual is consistent with "
              "the noise")
        return
    print(f"residual signature (after {after}; times from onset):")

    def view(v):
        if v is None:
            return "no fit"
        of = {"chain": " of the chain's residual", "baseline": " of the config's residual"}
        return (f"{v['frequency_hz']:.1f} Hz, ζ {v['damping_ratio']:.2f}, explains "
                f"{100 * v['explained_fraction']:.0f} %{of.get(v.get('from'), '')}")
    for e in sig:
        print(f"  {e['channel']:9s} {e['t_start_ms']:6.1f} .. {e['t_end_ms']:6.1f} ms, "
              f"{e['energy_fraction']:.2f} of the residual energy; transfer view (measured ≈ "
              f"H(predicted)): {view(e['views']['transfer'])}; residual view (damped sine): "
              f"{view(e['views']['residual'])}; hint rests on: {e['hint_rests_on'] or 'neither'}")
        print(f"            {e['hint']}")


def cmd_fit(a) -> int:
    from .. import config
    from ..analysis.cohort.batch import named_params
    from ..analysis.identification.fitting import fit, free_params, make_problem
    cfg, r = _run(a)
    problem = make_problem(r)
    free = named_params(cfg.spec, a.params) if a.params else free_params(cfg.spec)
    print(f"fit: {len(free)} parameters on {problem.n} samples", file=sys.stderr)
    r0 = problem.residual(cfg.spec)
    f = fit(problem, cfg.spec, free, starts=3, probes=10, coarse=False)   # full rate: no hurry
    unc = f.uncertainty()
    improved = f.rss < float(r0 @ r0)
    text = sys.stderr if getattr(a, "json", False) else sys.stdout
    for name, p in free:
        v = f.spec.effects[name][p.name]
        s = unc.get(f"{name}.{p.name}")
        ci = f" ± {1.96 * s:.4g} (95 %)" if s is not None else ""
        print(f"effects.{name}.{p.name} = {v:.6g}{ci} {p.unit}"
              + ("  [on a bound]" if f"effects.{name}.{p.name}" in f.on_bound() else ""),
              file=text)
    print(f"residual {math.sqrt(float(r0 @ r0) / problem.n):.2f}× noise -> {f.rms:.2f}× noise"
          + ("" if f.success else f" (did not converge: {f.message})"), file=text)
    doc = fit_doc(a, cfg, f, free)
    if getattr(a, "json_out", None):
        Path(a.json_out).write_text(dumps(doc) + "\n")
        print(f"fit: wrote {a.json_out}", file=sys.stderr)
    if getattr(a, "json", False):
        print(dumps(doc))
    if not improved or not f.success:
        print("fit: no improvement or no convergence; keeping the original config",
              file=sys.stderr)
        return 1
    out = a.config if getattr(a, "in_place", False) else a.output
    if out is None:           # the user's config is theirs: written over only when asked
        print(f"fit: no config written (-o OUT writes the refit config, --in-place "
              f"overwrites {a.config})", file=sys.stderr)
        return 0
    config.dump(cfg.with_spec(f.spec), out, header=made_from(
        a.config, f"refit by atb-neck fit on {a.bag}", a.drive))
    print(f"fit: wrote {out}", file=sys.stderr)
    return 0


def made_from(cfg_path, how: str, drive=None) -> str:
    """The first lines of a config a command writes: what it was made from, how, and the
    input's own comments (a YAML dump drops them)."""
    lines = [f"made from {cfg_path}: {how}"]
    if drive:
        lines.append(f"drive_topic {drive} (from --drive)")
    try:
        text = Path(cfg_path).read_text().splitlines()
    except OSError:
        text = []
    own = []
    for ln in text:              # whole-line comments, and a line's own (after " #")
        if ln.strip().startswith("#"):
            c = ln.strip()[1:].strip()
            if not c.startswith(("made from ", "comments of ", "drive_topic ")):
                own.append(c)    # (an earlier rewrite's own header is not copied again)
        elif " #" in ln:
            code, note = ln.split(" #", 1)
            own.append(f"{code.strip()}  ({note.strip()})")
    if own:
        lines += [f"comments of {cfg_path}:"] + [f"  {c}" for c in own]
    return "\n".join(lines)


def fit_doc(a, cfg, f, free) -> dict:
    """FIT.json (--json-out; also what --json prints): the fitted values, parameter names and
    covariance (SI) — what `atb-neck envelope --from-fit` samples."""
    cov = f.covariance()
    keys = [f"effects.{name}.{p.name}" for name, p in free]
    doc = {"format": "atb-neck fit/1", "bag": str(a.bag), "config": cfg.source,
           "parameters": keys, "units": [p.unit for _, p in free],
           "values": [float(f.spec.effects[name][p.name]) for name, p in free],
           "lower": [p.lower for _, p in free], "upper": [p.upper for _, p in free],
           "covariance": None if cov is None else cov.tolist(),
           "sigma": None if cov is None else [math.sqrt(max(float(c), 0.0))
                                               for c in cov.diagonal()],
           "on_bound": f.on_bound(), "residual_rms_over_noise": f.rms, "n": f.n,
           "success": bool(f.success)}
    return doc


def cmd_report(a) -> int:
    from ..analysis.reporting.report import write_report
    if a.config is None:
        from ..analysis.reporting.report import write_recording_report
        if a.ladder:
            raise UserError("--ladder needs --config (the ladder fits effects to a config)")
        ps = _passes(a)
        write_recording_report(ps, a.output, a.bag,
                               progress=lambda m: print(f"report: {m}", file=sys.stderr))
        print(f"report: wrote {a.output}", file=sys.stderr)
        if a.json:
            print(dumps({"output": str(a.output), "recording": str(a.bag),
                         "source": "predicted topics", "passes": len(ps)}))
        return 0
    cfg, r = _run(a)
    facts = {}
    corr = _corridors(a.corridors, cfg, r) if a.corridors else None
    write_report(r, a.output, ladder=a.ladder, progress=lambda m: print(f"report: {m}",
                                                                        file=sys.stderr),
                 facts=facts, corridors=corr)
    for name, (m, p) in facts.get("corridor_inside", {}).items():
        print(f"report: {name:14s} inside the corridor: measured {m * 100:3.0f} %, model "
              f"{p * 100:3.0f} % of the window's samples", file=sys.stderr)
    print(f"report: wrote {a.output}", file=sys.stderr)
    if a.json:
        print(dumps({"output": str(a.output), "bag": str(a.bag), "config": cfg.source,
                     **facts}))
    return 0


def _corridors(bags, cfg, r) -> dict:
    """ARCGen corridors (analysis/cohort/corridors.py) of the record-frame channels of ``bags``'
    measured head (the config's measured topic), for the report of run ``r``."""
    from ..analysis.cohort import corridors
    from ..analysis.evaluation import record_frame
    from ..bagio import read_bag
    topic = cfg.measured_topic
    m = r.bag.series.get(topic)
    if m is None or not record_frame.has_orientation(m):
        raise UserError(f"--corridors: {r.bag.path} does not measure the head's orientation "
                        f"on {topic}: the report has no record-frame section to draw them in")
    recs = []
    for b in bags:
        s = read_bag(b, topics={topic}).series.get(topic)
        if s is None or not record_frame.has_orientation(s):
            raise UserError(f"--corridors {b}: no measured head orientation on {topic}")
        recs.append((s.t - s.t[0], record_frame.measured_curves(s)))
    lo, hi = (v * 1e3 for v in record_frame.WINDOW)
    print(f"report: corridors of {len(recs)} records (ARCGen arc-length corridors, ±1 SD, "
          f"{lo:.0f}–{hi:.0f} ms from each record's zero)", file=sys.stderr, flush=True)
    from concurrent.futures import ProcessPoolExecutor

    from .. import cache
    with ProcessPoolExecutor(min(4, os.cpu_count() or 1)) as pool:   # one channel each
        return corridors.record_corridors(recs, map_=pool.map, memo=cache.memo(
            "corridors", corridors, dists=corridors.DEPENDS))


def cmd_ladder(a) -> int:
    from ..analysis.evaluation.channels import display
    from ..analysis.identification.ladder import ladder, ladder_doc, step_lines
    cfg, r = _run(a)
    steps = ladder(r, progress=lambda m: print(f"ladder: {m}", file=sys.stderr, flush=True))
    _write_ladder_config(a, cfg, r, steps)
    if a.json:
        print(dumps(ladder_doc(steps)))
        return 0
    for k, st in enumerate(steps):
        z, u = display("head_fz", st["rms"]["head_fz"])
        per = ", ".join(f"{n} {v:.2f}" for n, v in st["rms_over_floor"].items())
        print(f"step {k}: {st['added'] or 'baseline':24s} head-z RMS {z:.4f} {u}; × noise "
              f"floor: {per or 'none (no floor)'}, all "
              + (f"{st['combined_over_floor']:.2f}" if math.isfinite(st["combined_over_floor"])
                 else "n/a")
              + (f"  ({st['confidence']})" if st["confidence"] else ""))
        if k:
            for line in step_lines(st):
                print("        " + line)
    print(steps[-1].get("stop", ""))
    chains = steps[0].get("chains", [])
    if len(chains) > 1:
        print("chains tried (BIC on the first step's record; the lowest is kept):")
        for c in chains:
            print(f"  {' → '.join(c['effects']) or 'nothing':60s} BIC {c['bic']:10.1f}, "
                  f"{c['combined_over_floor']:.2f}× floor" + ("  (kept)" if c["chosen"] else ""))
    return 0


def _write_ladder_config(a, cfg, r, steps) -> None:
    from .. import config
    if not a.write_config:
        return
    added = " + ".join(s_["added"] for s_ in steps[1:]) or "nothing"
    prov = r.reconstruction
    config.dump(steps[-1]["config"], a.write_config, header=(
        f"{cfg.source} + {added}: the diagnose -> add ladder of atb-neck on {a.bag}"
        + (f"\n(the bag is {prov})" if prov else "")))
    print(f"ladder: wrote {a.write_config}", file=sys.stderr)


REFIT_HELP = ("parameters of the config to re-estimate with every candidate (uncertain "
              "values), e.g. effects.slip_joint.k1; adds to the params file's refit key")


def add_commands(sub) -> None:
    s = sub.add_parser("ladder", help="diagnose -> add -> ... until no further effect is named")
    opt.add_bag(s)
    opt.add_config(s)
    opt.add_drive(s)
    s.add_argument("--refit", nargs="+", metavar="EFFECT.PARAM", help=REFIT_HELP)
    s.add_argument("--write-config", metavar="OUT", help="write the last step's config to OUT "
                   "(a new file; its first lines say what it was made from)")
    opt.add_json(s)
    s.set_defaults(func=cmd_ladder)
    for name, fn, hlp in (("compare", cmd_compare, "metrics and failure windows vs measured"),
                          ("diagnose", cmd_diagnose, "which library effect is missing"),
                          ("fit", cmd_fit, "refit parameters of a config"),
                          ("report", cmd_report, "self-contained HTML report")):
        s = sub.add_parser(name, help=hlp)
        opt.add_bag(s, opt.BAG_HELP + (" (or a recording of the node)" if name in
                                       ("compare", "report") else ""))
        if name in ("compare", "report"):
            opt.add_config(s, required=False, what="simulate CFG (ROS 2 parameter YAML) on the "
                           "bag; without it, a recording is analysed from its own predicted/* "
                           "topics, pass by pass")
        else:
            opt.add_config(s)
        opt.add_drive(s)
        if name == "compare":
            s.add_argument("--cfc", type=float, default=60.0, metavar="CLASS",
                           help="SAE J211 channel class of the filter on both curves, Hz-like "
                                "class number (0 = unfiltered; default 60)")
        if name == "diagnose":
            s.add_argument("--write-config", metavar="OUT", help=opt.WRITE_CONFIG_HELP)
            s.add_argument("--refit", nargs="+", metavar="EFFECT.PARAM", help=REFIT_HELP)
        if name == "fit":
            s.add_argument("--params", nargs="*", metavar="KEY", help="parameters to fit, e.g. "
                           "effects.slip_joint.k1 (default: every fitted parameter of the "
                           "enabled effects)")
            where = s.add_mutually_exclusive_group()
            where.add_argument("-o", "--output", metavar="OUT", help="write the refit config to "
                               "OUT (without -o or --in-place nothing is written)")
            where.add_argument("--in-place", action="store_true", help="overwrite CFG with the "
                               "refit config (its first lines say what it was made from)")
            s.add_argument("--json-out", metavar="FIT.json",
                           help="write fitted values, names and covariance (SI) as JSON")
        if name == "report":
            s.add_argument("-o", "--output", required=True, metavar="OUT.html",
                           help="HTML file to write (self-contained: figures inline)")
            s.add_argument("--ladder", action="store_true", help="add the diagnose -> add "
                           "ladder (slow: one diagnosis per step)")
            s.add_argument("--corridors", nargs="+", metavar="BAG", help="draw the response "
                           "corridors of these records (e.g. a group of volunteers, this one "
                           "included or not) behind the record-frame curves: ARCGen, needs "
                           "the optional arcgen-python (atb_neck_ros[corridors])")
        opt.add_json(s)
        s.set_defaults(func=fn)
