"""Which library effect is missing? Fit each candidate, score it, and say how sure we are.

Candidates: effects absent from the config whose prerequisites are present (so `slip_joint`
for a ball-and-socket config). Each is fitted over its own parameters (bounded least squares
from the effect's typical values, with quasi-random restarts) jointly with the parameters
``refit`` names — the effects a ladder or the greedy search added before it, and the config
parameters the user marks uncertain (`_fit_candidate`); the config's other values are taken
as known. Re-estimating all of them would hide real effects: with the pitch joints locked, an
added head mass is exactly a change of k1/M, c1/M, k2/M.
Scores: ΔBIC against the baseline (n·ln RSS/n + k·ln n on the residuals whitened by the
residual noise floor, the baseline counted with k = its refit parameters; its likelihood part
scaled by the record's noise over the tested parameters, `robust`), the explained fraction of
the baseline residual, parameters with 1-σ uncertainty (sandwich), parameters on a bound,
how far the refit moved the earlier values. Candidates are ranked by the fit (BIC).

Verdict (`verdict`, two questions answered apart): which effect is next and how sure —
``high`` needs ΔBIC ≤ −10, ≥ 10 better than the runner-up and than each rival outside the
library (`alternatives`: a head-sensor mount, a clock offset), no fitted parameter of the
effect on a bound and the named effect carrying the chain that follows it, all on the noise's
scale when that chain is complete (`completeness.consistent`: the residual, channel by
channel, is what a correct model leaves — the head sensor's noise and the drive's through the
model) and on the misfit's (`verdict.misfit_scale`, a quasi-likelihood sandwich) when it is
not; and is anything left — ``complete`` with its reason, after the effect or after a greedy
continuation with further library effects (`_greedy_chain`). The σ of an effect named
`high` are profile-likelihood intervals (`profile`).
``ambiguous`` when significant but any of those fails, and when no candidate is significant
while the residual still fails completeness (``missing_effect`` null; the message names the
floors left); ``none`` only when no candidate is significant and the residual is the noise.
Every bound below is derived in its docstring from the distribution of its
statistic when the model is correct; none is tuned on our bags.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from ...errors import UserError
from ...model.effects import REGISTRY
from .. import pool
from ..evaluation.unmeasured import not_judged, sentence
from .alternatives import measurement_alternatives
from .completeness import (consistent, drive_noise_responses, residual_stats, store_stats,
                           structured_channels)
from .fitting import (Fit, bic, fit, jacobian, make_problem, mark_undetermined, refit_free,
                      unit_coordinates)
from .profile_likelihood import profile_sigma
from .results import Diagnosis
from .signature import residual_signature
from .verdict import (CHANNEL_WORDS, SEPARATED, SIGNIFICANT, adjusted_dbic, completeness_answer,
                      decide, lr_scale, unexplained, verdict_words)

GREEDY_DEPTH = 3
JOINT_NFEV = 12              # iterations of a joint refit (each a Jacobian of all its parameters)


def candidates_for(spec) -> list:
    return [name for name, eff in REGISTRY.items()
            if name not in spec.effects and all(r in spec.effects for r in eff.requires)]


def robust(fit_: Fit, problem, draws: int = 24, seed: int = 0, null_spec=None,
           null_refuted: bool = False) -> dict:
    """Uncertainties and significance that count the drive sensor's noise (a sandwich).

    ``Fit.uncertainty`` (s²(JᵀJ)⁻¹) and the BIC's n·ln(RSS/n) assume white residuals. Here
    they are not: the drive's noise passes through the model into the predicted channels,
    low-passed by its modes, so it is correlated in time and along the Jacobian's columns — on
    held-out bags with a noisy seat IMU the white-residual σ came out 2–3× too small, and a
    c2 of 4 ± 3 N·s²/m² (nothing) scored ΔBIC −39. With e the whitened residual noise,
    cov = A B A with A = (JᵀJ)⁻¹, B = E[Jᵀe eᵀJ]; e = the head sensors' white noise (variance
    (σ_measured/σ_floor)² per channel) + the drive noise through the fitted model, the latter
    by Monte Carlo: ``draws`` white drive-noise records of the quiet segment's σ per axis,
    each response = residual(drive + noise) − residual(drive) (linearised about the fit).

    Returns ``uncertainty`` (1-σ, SI; never below the white-residual σ, which also carries any
    misfit; for the effect named `high`, `diagnose` widens it to the profile-likelihood
    interval at the same noise scale, `profile`), ``cov_z`` (the sandwich in the fit's [0, 1]
    coordinates) and ``lr_scale`` c = tr(B₀A)/rank ≥ 1, the mean eigenvalue of the sandwich over
    the white covariance (unit variance in floors): the likelihood-ratio statistic of the fit,
    under this noise, is c times what white noise would give (Rotnitzky & Jewell 1990,
    Biometrika 77:485), so the ΔBIC's likelihood part is divided by c (`adjusted_dbic`).
    That distribution is the LR's under the null hypothesis, so B₀ propagates the drive noise
    through the null model ``null_spec`` (the model the candidate is added to), not through
    the fitted alternative: a pitch joint passes the drive's x noise into the predicted pitch
    rate, the locked null does not, and the alternative's c (≈ 500 at a drive σ twice the
    head's) had divided a likelihood ratio of 7 700 for a true neck-pitch effect, whose
    baseline residual was 157× the floor, down to "none". The fitted values' σ keep B (the
    alternative's noise: their own sampling distribution).

    ``null_refuted``: the null model already fails completeness (its residual is not what a
    correct model leaves), so the LR's distribution under it guards nothing — the null cannot
    be the truth. Then c is the smaller of the null's and the fitted alternative's scale (the
    LR's under the other description of the truth on offer). A null whose earlier effect bent
    its values to mimic the missing one can amplify the drive noise enormously (a head pitch
    joint fitted alone to a helmet record came out soft and undamped: over the helmet's
    parameters c ≈ 18 000 under it, 111 under the fitted pair) and would otherwise call the
    true helmet, which took the residual from 104 to 1.07 floors, insignificant."""
    plain = fit_.uncertainty()
    J = fit_.jac
    if J is None or fit_.n <= fit_.k or J.shape[0] != problem.n:
        return {"uncertainty": plain, "lr_scale": 1.0}
    w = np.concatenate([np.full(len(tm), (problem.noise.get(nm, s) / s) ** 2)
                        for nm, tm, _, s in problem.chans])
    white = J.T @ (w[:, None] * J)
    B, B0 = white.copy(), white.copy()
    if np.any(np.asarray(problem.drive_noise, float) > 0):
        for spec, M in ((fit_.spec, B), (null_spec, B0)):
            if spec is None:
                continue
            for d in drive_noise_responses(problem, spec, draws, seed):
                g = J.T @ d
                M += np.outer(g, g) / draws
        if null_spec is None:
            B0 = B
    A = np.linalg.pinv(J.T @ J)
    cov = A @ B @ A
    out = {}
    for i, (name, p) in enumerate(fit_.free):
        key = f"{name}.{p.name}"
        sig = float(np.sqrt(max(cov[i, i], 0.0)) * (p.upper - p.lower))
        out[key] = max(sig, plain.get(key, 0.0))
    # the tested parameters: those of effects the null lacks (all of them without a null);
    # the others (a joint refit's earlier effects) are nuisance parameters of the test
    tested = [i for i, (name, _) in enumerate(fit_.free)
              if null_spec is None or name not in null_spec.effects] or list(range(fit_.k))
    c = lr_scale(A, B0, tested)
    if null_refuted:
        c = min(c, lr_scale(A, B, tested))
    return {"uncertainty": out, "lr_scale": max(c, 1.0), "cov_z": cov}


_PROBLEM = None


def _init(problem):
    global _PROBLEM
    _PROBLEM = problem


def _fit_candidate(args):
    """Search the candidate's own parameters (restarts, the earlier effects at their values),
    then fit it jointly with the parameters ``refit`` names (the effects added before it, the
    parameters the user marks as uncertain) from there: an earlier effect fitted while this
    one was missing has bent its values to mimic it (a head pitch joint softened to mimic a
    helmet's added mass), and from those values the candidate alone may not even lower the
    BIC. When the joint fit from the bent values is still not significant and ``fresh``, it is
    tried once more from scratch — the earlier effects back at their typical values, as if
    the pair had been fitted together from the start (a soft head's joint fitted alone came
    out at S1 10.5, V1 0 against a truth of 60, 1.0, and no path led from there to the
    helmet). ``fresh`` is the first round of a diagnosis (the ladder's step); the greedy
    completeness search does without it, for speed. The joint fit is the candidate's fit:
    its σ, its Jacobian (what the completeness null projects out) and its BIC."""
    base_spec, name, refit, with_stats, fresh = args
    spec = base_spec.with_effect(name, REGISTRY[name].typical())
    own = [(name, p) for p in REGISTRY[name].fitted()]
    f = fit(_PROBLEM, spec, own, starts=2, probes=12)
    joint = own + [pair for pair in refit_free(base_spec, refit) if pair[0] != name]
    if len(joint) > len(own):
        j = fit(_PROBLEM, f.spec, joint, starts=1, probes=0, max_nfev=JOINT_NFEV)
        if j.rss > f.rss or j.jac is None:      # the joint search lost ground: its Jacobian
            j = fit(_PROBLEM, f.spec, joint, starts=1, probes=0, max_nfev=1, coarse=False)
        gain = bic(j.rss, j.n, j.k) - bic(_PROBLEM.baseline_rss, j.n, j.k - len(own))
        if fresh and gain > SIGNIFICANT:
            scratch = spec
            for n in refit:
                if "." not in n and n != name:       # whole effects the ladder added
                    scratch = scratch.with_effect(n, REGISTRY[n].typical())
            g = fit(_PROBLEM, scratch, joint, starts=1, probes=0, max_nfev=2 * JOINT_NFEV)
            if g.rss < j.rss and g.jac is not None:
                j = g
        f = j
    mark_undetermined(_PROBLEM, f)
    # its completeness statistics here, in the worker (the Monte Carlo null is the cost)
    return name, f, residual_stats(f, _PROBLEM) if with_stats else None


def _fit_all(problem, base_spec, names, workers, progress, refit=(), with_stats=False,
             fresh=False):
    r = problem.residual(base_spec)
    problem.baseline_rss = float(r @ r)          # what a candidate must improve on
    jobs = [(base_spec, n, tuple(refit), with_stats, fresh) for n in names]

    def collect(results):
        out = {}
        for k, (name, f, st) in enumerate(results, 1):
            out[name] = f
            if st is not None:
                store_stats(problem, f, st)
            progress(f"fitted {name} ({k}/{len(jobs)})")
        return out
    if workers > 1 and len(jobs) > 1:
        return collect(pool.map_round(workers, _init, (problem,), _fit_candidate, jobs,
                                      stamp=tuple(REGISTRY.items())))
    _init(problem)
    return collect(map(_fit_candidate, jobs))


def diagnose(run, workers: int | None = None, progress=None, refit=()) -> Diagnosis:
    """Diagnose the config of ``run`` against its bag: a :class:`~.results.Diagnosis`, the
    docs/design.md §6 JSON object with the fits, the fitting problem and the chain's end spec
    as attributes (for --write-config, the ladder and the report).

    ``refit``: effects of the config whose parameters are re-estimated jointly with every
    candidate (the ladder passes the effects it added itself; the user's own config values
    are otherwise taken as known). The greedy completeness search does the same with the
    effects it adds."""
    progress = progress or (lambda msg: print(f"diagnose: {msg}", file=sys.stderr, flush=True))
    workers = workers or min(2, os.cpu_count() or 1)
    spec = run.cfg.spec
    refit = tuple(dict.fromkeys(tuple(refit) + tuple(run.cfg.refit)))
    refit_free(spec, refit)                      # a refit naming a disabled effect: one line
    gaps = getattr(run, "gaps", [])
    blind = not_judged(gaps)                     # effects the record's missing axes hide
    names = [n for n in candidates_for(spec) if n not in blind]
    if not names:
        raise UserError(f"{run.cfg.source}: the config already contains every library effect "
                        "whose prerequisites are met; nothing left to test"
                        + (f" ({sentence(gaps)})" if gaps else ""))
    problem = make_problem(run)
    base = _baseline(problem, spec, refit)
    rss_given = base.rss
    progress(f"fitting {len(names)} candidates: {', '.join(names)}")
    fits = _fit_all(problem, base.spec, names, workers, progress, refit, with_stats=True,
                    fresh=True)
    _polish_best_two(problem, fits)
    # significance under the record's noise (`robust`): only a candidate significant under
    # white noise can be significant at all (the adjustment only shrinks the evidence)
    rob, dbic = {}, {}
    refuted = not consistent(base, problem)
    for name, f in fits.items():
        d = f.bic - base.bic
        rob[name] = robust(f, problem, null_spec=base.spec, null_refuted=refuted) \
            if d <= SIGNIFICANT else \
            {"uncertainty": f.uncertainty(), "lr_scale": 1.0}
        dbic[name] = adjusted_dbic(d, f.k - base.k, f.n, rob[name]["lr_scale"])
    # ranked by the fit itself (one noise model for all); c only scales the evidence
    ranked = sorted(fits.items(), key=lambda kv: kv[1].bic)
    cands = [_candidate(name, f, base, problem, rob[name], dbic[name]) for name, f in ranked]
    progress("rivals outside the library: sensor mount, clock offset, DAQ filter")
    alts = _rivals(problem, base)
    verdict, end = _verdict(problem, base, ranked, rob, workers, progress, tuple(refit), alts)
    if gaps:
        _verdict_without(verdict, gaps, blind)
    verdict["complete"], verdict["complete_reason"] = completeness_answer(verdict)
    if verdict["missing_effect"] and not verdict["complete"]:   # the second answer, beside
        verdict["reason"] += f"; not complete: {verdict['complete_reason']}"
    _named_sigma(problem, ranked[0], rob[ranked[0][0]], cands[0], verdict, progress)
    moved = [m for m in cands[0]["refit"] if abs(m["moved_sigma"]) > 1.0]
    if moved and verdict.get("missing_effect"):
        verdict["refit_moved"] = moved
        verdict["reason"] += "; the joint refit moved " + ", ".join(refit_words(moved))
    # what the residual left after the best chain looks like (docs/design.md §7.3)
    progress("residual signature")
    # the verdict already judged the chain's end channel by channel: reuse those tests
    judged = verdict.get("completeness", {}).get("by_channel")
    signature = residual_signature(problem, end.spec,
                                   structured_channels(problem, end.spec, judged), baseline=spec)
    return Diagnosis({
        "noise": {k: float(v) for k, v in problem.noise.items()},
        "residual_noise": {k: fl.sigma for k, fl in problem.floors.items()},
        "residual_noise_dof": {k: fl.dof for k, fl in problem.floors.items()},
        "baseline_rms_over_noise": float(np.sqrt(rss_given / problem.n)),
        "baseline_residual": residual_stats(base, problem),
        "candidates": cands,
        "unmeasured": [g.as_dict() for g in gaps],
        "outside_library": [{"rival": a["label"], "params": a["params"],
                             "delta_bic_white": float(a["bic"] - base.bic)} for a in alts],
        "verdict": verdict,
        "residual_signature": signature,
    }, fits={"baseline": base, **{n: f for n, f in ranked}}, problem=problem,
        chain_spec=end.spec)


def _polish_best_two(problem, fits) -> None:
    """The best two polished at the full rate (the named one and the one it must be separated
    from): the search converges on the 1/3-rate record and its short full-rate refinement
    stops on its budget, up to ~1 σ away."""
    for top in sorted(fits, key=lambda n: fits[n].bic)[:2]:
        polished = fit(problem, fits[top].spec, fits[top].free, starts=1, probes=0,
                       coarse=False)
        if polished.rss < fits[top].rss and polished.jac is not None:
            fits[top] = mark_undetermined(problem, polished)


def _rivals(problem, base) -> list:
    """The outside-library rivals, fitted on top of the baseline: its parameters count too."""
    alts = measurement_alternatives(problem, base.spec)
    for a in alts:
        a["k"] += base.k
        a["bic"] = float(bic(a["rss"], problem.n, a["k"]))
    return alts


def _named_sigma(problem, best, rob, cand, verdict, progress) -> None:
    """The effect named with confidence: σ by profile likelihood where its valley bends;
    the best candidate's correlations."""
    top, f_top = best
    if verdict["confidence"] == "high" and "cov_z" in rob:
        progress(f"profile likelihood of {top}")
        prof = profile_sigma(problem, f_top, rob["cov_z"], {top})
        cand["uncertainty"] = {k: max(v, prof.get(f"{top}.{k}", 0.0))
                               for k, v in cand["uncertainty"].items()}
    if "cov_z" in rob:
        cand["correlation"] = correlation(f_top, rob["cov_z"])


def _baseline(problem, spec, refit) -> Fit:
    """The baseline: the config as given; the parameters ``refit`` names were (or, the user
    says, may have been) fitted to this record, so they count in its BIC and its Jacobian
    is what the completeness null projects out (`completeness._fitted`)."""
    given = refit_free(spec, refit)
    if given:
        r0, J0 = jacobian(problem, spec, given)
    else:
        r0, J0 = problem.residual(spec), None
    return Fit(spec, given, unit_coordinates(spec, given), float(r0 @ r0), problem.n, J0,
               True, "baseline as given")


def _candidate(name, f, base, problem, rob, dbic) -> dict:
    """One candidate's row of the diagnosis (docs/design.md §6)."""
    idle = f.undetermined()
    return {
        "effect": name,
        "params": {k: float(v) for k, v in f.spec.effects[name].items()},
        "uncertainty": {k.split(".", 1)[1]: v for k, v in rob["uncertainty"].items()
                        if k.startswith(name + ".") and f"effects.{k}" not in idle},
        "undetermined": idle,
        "explained_fraction": float(1.0 - f.rss / base.rss),
        "delta_bic": float(dbic),
        "delta_bic_white": float(f.bic - base.bic),
        "lr_scale": rob["lr_scale"],
        "on_bound": f.on_bound({name}),
        "residual_rms_over_noise": f.rms,
        "residual_by_channel": residual_stats(f, problem),
        "converged": f.success,
        "refit": refit_moves(base.spec, f, rob["uncertainty"]),
    }


def refit_moves(base_spec, f, sigma) -> list:
    """[{param, unit, before, after, sigma, moved_sigma}] of the parameters ``f`` re-estimated
    that were in the model before the candidate (the joint refit's earlier effects and the
    user's ``refit``): how far the joint fit moved each, in its own σ (``sigma``: SI, by
    "effect.param")."""
    out, idle = [], set(f.undetermined())
    for name, p in f.free:
        if name not in base_spec.effects or f"effects.{name}.{p.name}" in idle:
            continue
        before, after = float(base_spec.effects[name][p.name]), float(f.spec.effects[name][p.name])
        sg = float(sigma.get(f"{name}.{p.name}", 0.0))
        out.append({"param": f"effects.{name}.{p.name}", "unit": p.unit, "before": before,
                    "after": after, "sigma": sg,
                    "moved_sigma": (after - before) / sg if sg > 0 else 0.0})
    return out


def refit_words(moved) -> list:
    """`refit_moves` entries as a person reads them: "effects.head_pitch.S1 10.5 → 59.45
    N·m/rad (+124.0σ)"."""
    return [f"{m['param']} {m['before']:.4g} → {m['after']:.4g} {m['unit']} "
            f"({m['moved_sigma']:+.1f}σ)" for m in moved]


def correlation(f, cov_z) -> dict:
    """{"params": [...], "matrix": [[...]]}: the correlation of the fitted parameters of ``f``
    (its sandwich covariance, `robust`). |r| near 1: the record cannot separate the pair."""
    sd = np.sqrt(np.clip(np.diag(cov_z), 0.0, None))
    idle = set(f.undetermined())
    ok = (sd > 0) & np.array([f"effects.{n}.{p.name}" not in idle for n, p in f.free])
    r = np.where(np.outer(ok, ok), cov_z / np.where(np.outer(ok, ok), np.outer(sd, sd), 1.0), 0.0)
    keep = np.nonzero(ok)[0]
    return {"params": [f"effects.{f.free[i][0]}.{f.free[i][1].name}" for i in keep],
            "matrix": [[round(float(r[i, j]), 4) for j in keep] for i in keep]}


def _verdict_without(verdict, gaps, blind) -> None:
    """The verdict of a record that lacks axes (`unmeasured`), said first. A residual the
    judged effects leave is not "outside the library" when effects were left out for want of
    an axis: they may be what remains, so nothing is named (the best judged one is kept as
    ``best_judged``)."""
    verdict["unmeasured"] = [g.as_dict() for g in gaps]
    comp = verdict.get("completeness", {})
    if blind and not comp.get("consistent", True):
        named = verdict["missing_effect"]
        chain = " + ".join(comp.get("chain") or []) or "the config as given"
        verdict.update(missing_effect=None, confidence="ambiguous", best_judged=named)
        verdict["reason"] = (
            f"the effects that can be judged do not explain the record: after {chain} "
            f"{unexplained(comp['by_channel'])}; the effects left out may be what remains: "
            f"measure the missing axes to decide")
    verdict["reason"] = f"{sentence(gaps)}. " + verdict["reason"]


def _verdict(problem, base, ranked, rob, workers, progress, refit=(), alts=()):
    """(verdict, the fit at the chain's end): the first answer (`verdict.decide`) after the
    greedy chain that follows the best candidate (`_greedy_chain`); `none` or a null
    ``missing_effect`` (and the baseline as the end) when none is significant (on the
    noise's scale: the misfit's only ever shrinks the evidence)."""
    best_name, best = ranked[0]
    d_best = adjusted_dbic(best.bic - base.bic, best.k - base.k, best.n,
                           rob[best_name]["lr_scale"])
    if d_best > SIGNIFICANT:
        why = ("no candidate is significant (best " f"{best_name}: ΔBIC {d_best:.1f} > "
               f"{SIGNIFICANT:g})")
        st = residual_stats(base, problem)
        if consistent(base, problem, st):
            # `none` only here: the model as given explains the data
            return {"missing_effect": None, "confidence": "none",
                    "reason": why + "; the model already fits to the noise",
                    "completeness": {"chain": [], "by_channel": st, "consistent": True}}, base
        return {"missing_effect": None, "confidence": "ambiguous",
                "reason": f"no library effect explains the remaining residual: "
                          f"{unexplained(st)}; {why}; see residual_signature",
                "completeness": {"chain": [], "by_channel": st, "consistent": False}}, base
    chain_end = _greedy_chain(problem, ranked, workers, progress, refit)
    measurement = REGISTRY[best_name].measurement is not None
    return decide(problem, base, ranked, rob, alts, measurement, chain_end), chain_end[2]


def _greedy_chain(problem, ranked, workers, progress, refit):
    """(chain, steps, fit, stats, complete): from the best candidate, refit every remaining
    candidate jointly with the chain so far and add the best while it is significant (an
    effect insignificant alone can matter once another is in: muscle after seat coupling),
    until the residual is consistent with the noise or GREEDY_DEPTH additions."""
    best_name, best = ranked[0]
    chain, steps, cur = [best_name], [], best
    st = residual_stats(best, problem)
    complete = consistent(best, problem, st)
    remaining = [n for n, _ in ranked[1:]]
    while not complete and remaining and len(steps) < GREEDY_DEPTH:
        progress(f"completeness: searching greedily after {' + '.join(chain)}")
        more = _fit_all(problem, cur.spec, remaining, workers, progress, refit + tuple(chain))
        nxt, nf = min(more.items(), key=lambda kv: kv[1].bic)
        d = nf.bic - cur.bic
        if d > SIGNIFICANT or adjusted_dbic(d, nf.k - cur.k, nf.n, robust(
                nf, problem, null_spec=cur.spec, null_refuted=True)["lr_scale"]) > SIGNIFICANT:
            break
        chain.append(nxt)
        remaining.remove(nxt)
        steps.append((nxt, cur, nf))
        cur = nf
        st = residual_stats(cur, problem)
        complete = consistent(cur, problem, st)
    return chain, steps, cur, st, complete
