"""The modelling loop made explicit: baseline → +effect → +effect … until the diagnosis names
nothing more.

Each step diagnoses the current config, adds the best candidate at its fitted values when it is
significant (ΔBIC ≤ −10; its confidence is recorded) and measures the error again. From step 2
on, every candidate is fitted jointly with the effects the ladder has already added (each was
first fitted while the others were still missing, and may have bent its values to mimic them);
the config's own values stay as given unless its ``refit`` key marks them.

Order: when the best first step leaves a residual that no greedy continuation with library
effects completes, the first step may be the wrong one (a head pitch joint bent to mimic a
helmet's mass explains most of the residual and blocks the helmet). The ladder then also climbs
from the runner-up(s) first — a beam of width ``beam`` over the first step — and keeps the
chain with the lowest BIC on the first step's record (the same whitening for every chain, k =
all the parameters the chain fitted). Every chain tried is listed in ``steps[0]["chains"]``.
"""

from __future__ import annotations

import numpy as np

from ...errors import UserError
from ...model.effects import REGISTRY
from ..evaluation.channels import channels
from ..evaluation.runs import run as run_config
from .diagnosis import SIGNIFICANT, diagnose
from .fitting import WINDOW, bic

BEAM = 2                 # first steps tried when the best one leaves the record incomplete


def _rms(r):
    """Per-channel RMS residual (SI) over the window the fits score."""
    out = {}
    for name, ch in channels(r).items():
        sel = (ch.t >= r.t_ref + WINDOW[0]) & (ch.t <= r.t_ref + WINDOW[1])
        out[name] = float(np.sqrt(np.mean(ch.residual[sel] ** 2)))
    return out


def over_floor(steps) -> None:
    """Add to each step ``rms_over_floor`` (per scored channel: RMS error over the fit window
    in units of its residual noise floor, docs/design.md §7.2 — the quantity the fits minimise, 1 =
    consistent with the noise) and ``combined_over_floor`` (all those channels together,
    sample-weighted). Each step uses the floor of its own diagnosis (the last one known when
    the ladder stopped before diagnosing it)."""
    floors = {}
    for st in steps:
        floors = st.get("residual_noise") or floors
        per = {k: st["rms"][k] / sd for k, sd in floors.items() if k in st["rms"]}
        st["rms_over_floor"] = per
        st["combined_over_floor"] = (float(np.sqrt(np.mean([v * v for v in per.values()])))
                                     if per else float("nan"))


def _step(cfg, f, name, confidence, reason, r0, d):
    cfg = cfg.with_spec(f.spec)
    cur = run_config(cfg, r0.bag.path, r0.drive_topic)
    return cur, {"config": cfg, "added": name, "confidence": confidence, "reason": reason,
                 "rms": _rms(cur), "total_rms_over_noise": f.rms, "diagnosis": d}


def _climb(r0, steps, max_steps, progress, first=None, workers=None):
    """Go on from the last of ``steps`` (its run is rebuilt from its config) until the
    diagnosis names nothing or ``max_steps`` additions; returns the steps."""
    cfg = steps[-1]["config"]
    cur = r0 if len(steps) == 1 else run_config(cfg, r0.bag.path, r0.drive_topic)
    while len(steps) <= max_steps:
        k = len(steps)
        progress(f"ladder step {k}: diagnosing {', '.join(cfg.spec.effects)}")
        try:
            added = [st["added"] for st in steps[1:]]
            d = first if (k == 1 and first is not None) else \
                diagnose(cur, workers, progress=lambda m: progress("  " + m), refit=added)
        except UserError as e:               # "nothing left to test" ends the ladder
            steps[-1]["stop"] = str(e)
            break
        steps[-1]["noise"] = d["noise"]
        steps[-1]["residual_noise"] = d.get("residual_noise", {})
        if len(steps) == 1:
            steps[0]["total_rms_over_noise"] = d["baseline_rms_over_noise"]
            steps[0]["diagnosis"] = d
        v = d["verdict"]
        if v["missing_effect"] is None or d["candidates"][0]["delta_bic"] > SIGNIFICANT:
            # "none" only when the residual is the noise; else "ambiguous" with its floors
            steps[-1]["stop"] = f"verdict {v['confidence']}: {v['reason']}"
            steps[-1]["stop_confidence"] = v["confidence"]
            steps[-1]["stop_diagnosis"] = d
            break
        f = d.fits[v["missing_effect"]]      # fitted jointly with the earlier additions
        cur, st = _step(cfg, f, v["missing_effect"], v["confidence"], v.get("reason", ""),
                        r0, d)
        cfg = st["config"]
        steps.append(st)
    return steps


def chain_bic(steps, problem) -> float:
    """BIC of a chain's last config on ``problem`` (the first step's record and whitening):
    n·ln(RSS/n) + k·ln n with k the parameters the chain added (each effect's fitted ones)."""
    r = problem.residual(steps[-1]["config"].spec)
    k = sum(len(REGISTRY[st["added"]].fitted()) for st in steps[1:])
    return float(bic(float(r @ r), problem.n, k))


def ladder(r0, max_steps: int = 5, progress=None, first=None, beam: int = BEAM,
           workers: int | None = None):
    """Steps [{config, added, confidence, reason, rms (per channel, SI), total_rms_over_noise
    (all scored channels, noise-whitened: what the fits minimise), noise, residual_noise,
    rms_over_floor, combined_over_floor (see `over_floor`)}], baseline first; the last step
    carries ``stop`` (why the ladder ended) and the first ``chains`` (every chain tried, see
    the module docstring). ``first``: a diagnosis of ``r0`` already made (the report's),
    reused for step 1; ``workers``: the diagnoses' (1: in this process, as a batch worker
    whose records are the parallel axis)."""
    progress = progress or (lambda m: None)
    base = {"config": r0.cfg, "added": None, "confidence": None, "reason": "baseline",
            "rms": _rms(r0)}
    best = _climb(r0, [base], max_steps, progress, first, workers)
    d0 = best[0].get("diagnosis")
    tried = [best]
    if d0 is not None and len(best) > 1 and beam > 1 and \
            not d0["verdict"].get("completeness", {}).get("consistent", True):
        named = d0["verdict"]["missing_effect"]
        for c in [c for c in d0["candidates"] if c["effect"] != named][:beam - 1]:
            if c["delta_bic"] > SIGNIFICANT:
                break
            progress(f"ladder: {named} first left the record incomplete; trying "
                     f"{c['effect']} first")
            f = d0.fits[c["effect"]]
            _, st = _step(r0.cfg, f, c["effect"], "ambiguous",
                          f"tried first in place of {named} (runner-up, ΔBIC "
                          f"{c['delta_bic']:.1f})", r0, d0)
            head = {k: v for k, v in best[0].items()
                    if k not in ("stop", "stop_confidence", "stop_diagnosis")}
            tried.append(_climb(r0, [head, st], max_steps, progress, workers=workers))
    problem = d0.problem if d0 is not None else None
    scores = [chain_bic(c, problem) if problem is not None else 0.0 for c in tried]
    steps = tried[int(np.argmin(scores))]
    for c in tried:
        over_floor(c)
    steps[0] = dict(steps[0], chains=[
        {"effects": [st["added"] for st in c[1:]], "bic": s,
         "combined_over_floor": c[-1]["combined_over_floor"], "chosen": c is steps,
         "stop": c[-1].get("stop", "")} for c, s in zip(tried, scores)])
    return steps


def ladder_doc(steps) -> dict:
    """The JSON of a ladder (`atb-neck ladder --json`, `batch ladder`): per step what was
    added, with what confidence and why, the errors (SI, and in noise floors), why it stopped,
    the chains tried and the last config's parameters."""
    from ... import config as cfgmod
    return {"steps": [{"added": st["added"], "confidence": st["confidence"],
                       "reason": st.get("reason", ""), "rms": st["rms"],
                       "rms_over_floor": st["rms_over_floor"],
                       "combined_over_floor": st["combined_over_floor"]} for st in steps],
            "stop": steps[-1].get("stop", ""),
            "chains": [{k: c[k] for k in ("effects", "bic", "combined_over_floor", "chosen")}
                       for c in steps[0].get("chains", [])],
            "final_config": cfgmod.to_params(steps[-1]["config"])}


def step_lines(st) -> list:
    """What a ladder step fitted, for a person: the added effect's values ± σ (with units;
    parameters the record cannot determine said so), what its joint refit moved, and the
    strongest correlations of that joint fit (|r| ≥ 0.8: the pairs one record cannot
    separate)."""
    from .diagnosis import refit_words
    from ..reporting.wording import with_sigma
    d, name = st["diagnosis"], st["added"]
    c = next(c for c in d["candidates"] if c["effect"] == name)
    eff = REGISTRY[name]
    vals = [f"{p.name} {with_sigma(c['params'][p.name], c['uncertainty'][p.name], p.unit)}"
            for p in eff.fitted() if p.name in c["uncertainty"]]
    idle = [k.rsplit(".", 1)[1] for k in c.get("undetermined", [])]
    out = [f"fitted {name}: " + ", ".join(vals)
           + (f" ({', '.join(idle)}: not determined by this record)" if idle else "")]
    out += [f"the joint refit moved {w}" for w in refit_words(d["verdict"].get("refit_moved", []))]
    cor = c.get("correlation")
    if cor:
        names, m = cor["params"], cor["matrix"]
        pairs = sorted(((abs(m[i][j]), names[i], names[j], m[i][j])
                        for i in range(len(names)) for j in range(i)), reverse=True)
        strong = [f"{a.split('.', 1)[1]} ~ {b.split('.', 1)[1]} r {r:+.2f}"
                  for x, a, b, r in pairs if x >= 0.8]
        if strong:
            out.append("strongly correlated in the joint fit: " + "; ".join(strong))
    return out
