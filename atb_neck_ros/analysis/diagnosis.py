"""Which library effect is missing? Fit each candidate, score it, and say how sure we are.

Candidates: effects absent from the config whose prerequisites are present (so `slip_joint`
for a ball-and-socket config). Each is fitted over its own parameters, the config's values
being taken as known (bounded least squares from the effect's typical values, with
quasi-random restarts). Re-estimating the config's parameters too would hide real effects:
with the pitch joints locked, an added head mass is exactly a change of k1/M, c1/M, k2/M.
(`atb-neck fit` re-estimates existing parameters when that is what the user wants.)
Scores: ΔBIC against the baseline (n·ln RSS/n + k·ln n on the noise-whitened residuals, the
baseline counted with k = 0), the explained fraction of the baseline residual, parameters
with 1-σ uncertainty, parameters on a bound.

Verdict (SPEC §6): ``high`` needs ΔBIC ≤ −10, ≥ 10 better than the runner-up, no fitted
parameter of the effect on a bound, and completeness: the residual is consistent with the
measurement noise (whitened RMS ≤ 1.3, each channel ≤ 1.5, mean lag-1 autocorrelation ≤ 0.3)
after adding it, or
becomes so when the search continues greedily with further library effects. ``ambiguous`` when
significant but any of those fails; ``none`` when no candidate is significant.
"""

from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..errors import UserError
from ..model.effects import REGISTRY
from .fitting import Fit, _z, fit, make_problem
from .signature import residual_signature

SIGNIFICANT = -10.0
CONSISTENT_RMS = 1.3
CHANNEL_RMS = 1.5
WHITE_LAG1 = 0.3
GREEDY_DEPTH = 3


def candidates_for(spec) -> list:
    return [name for name, eff in REGISTRY.items()
            if name not in spec.effects and all(r in spec.effects for r in eff.requires)]


def residual_stats(fit_: Fit, problem) -> dict:
    """Per channel: whitened residual RMS (× noise) and lag-1 autocorrelation (whiteness)."""
    r = problem.residual(fit_.spec)
    out, i = {}, 0
    for name, tm, _, _ in problem.chans:
        seg = r[i:i + len(tm)]
        i += len(tm)
        c = seg - seg.mean()
        den = float(c @ c)
        lag1 = float(c[1:] @ c[:-1]) / den if den > 0 and len(c) > 3 else 0.0
        out[name] = {"rms_over_noise": float(np.sqrt(np.mean(seg * seg))), "lag1": lag1,
                     "n": len(seg)}
    return out


def consistent(fit_: Fit, problem) -> bool:
    """Residual consistent with the measurement noise: whitened RMS ≤ 1.3 overall, every
    channel ≤ 1.5, and the sample-weighted lag-1 autocorrelation ≤ 0.3. (Sensor noise on the
    drive excites lightly damped modes in the model, so one channel alone may be coloured.)"""
    st = residual_stats(fit_, problem)
    n = sum(v["n"] for v in st.values())
    lag = sum(v["lag1"] * v["n"] for v in st.values()) / n if n else 0.0
    return (fit_.rms <= CONSISTENT_RMS and lag <= WHITE_LAG1
            and all(v["rms_over_noise"] <= CHANNEL_RMS for v in st.values()))


_PROBLEM = None


def _init(problem):
    global _PROBLEM
    _PROBLEM = problem


def _fit_candidate(args):
    """Search the candidate's own parameters (restarts), then, when earlier additions are to
    be re-estimated, a short joint refinement of all of them from there — skipped when the
    candidate's own search does not even lower the BIC (its RSS gain does not pay for its
    parameters, so it is not a step of the chain)."""
    base_spec, name, refit = args
    spec = base_spec.with_effect(name, REGISTRY[name].typical())
    own = [(name, p) for p in REGISTRY[name].fitted()]
    f = fit(_PROBLEM, spec, own, starts=2, probes=12)
    gain = f.n * np.log(f.rss / _PROBLEM.baseline_rss) + f.k * np.log(f.n)
    if refit and gain < 0.0:
        joint = own + [(n, p) for n in REGISTRY if n in refit for p in REGISTRY[n].fitted()]
        j = fit(_PROBLEM, f.spec, joint, starts=1, probes=0, max_nfev=10)
        f = j if j.rss <= f.rss else Fit(f.spec, joint, _z(f.spec, joint), f.rss, f.n, None,
                                         f.success, f.message)
    return name, f


def _fit_all(problem, base_spec, names, workers, progress, refit=()):
    r = problem.residual(base_spec)
    problem.baseline_rss = float(r @ r)          # what a candidate must improve on
    jobs = [(base_spec, n, tuple(refit)) for n in names]

    def collect(results):
        out = {}
        for k, (name, f) in enumerate(results, 1):
            out[name] = f
            progress(f"fitted {name} ({k}/{len(jobs)})")
        return out
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(workers, initializer=_init, initargs=(problem,)) as ex:
            return collect(ex.map(_fit_candidate, jobs))
    _init(problem)
    return collect(map(_fit_candidate, jobs))


def diagnose(run, workers: int | None = None, progress=None, refit=()) -> dict:
    """Diagnose the config of ``run`` against its bag. Returns the SPEC §6 JSON object plus
    ``_fits`` (internal, for --write-config and reports).

    ``refit``: effects of the config whose parameters are re-estimated jointly with every
    candidate (the ladder passes the effects it added itself; the user's own config values
    are otherwise taken as known). The greedy completeness search does the same with the
    effects it adds."""
    progress = progress or (lambda msg: print(f"diagnose: {msg}", file=sys.stderr, flush=True))
    workers = workers or min(2, os.cpu_count() or 1)
    spec = run.cfg.spec
    names = candidates_for(spec)
    if not names:
        raise UserError(f"{run.cfg.source}: the config already contains every library effect "
                        "whose prerequisites are met; nothing left to test")
    problem = make_problem(run)
    r0 = problem.residual(spec)
    rss_given = float(r0 @ r0)
    base = Fit(spec, [], np.zeros(0), rss_given, problem.n, None, True, "baseline as given")
    progress(f"fitting {len(names)} candidates: {', '.join(names)}")
    fits = _fit_all(problem, base.spec, names, workers, progress, refit)
    ranked = sorted(fits.items(), key=lambda kv: kv[1].bic)
    cands = []
    for name, f in ranked:
        cands.append({
            "effect": name,
            "params": {k: float(v) for k, v in f.spec.effects[name].items()},
            "uncertainty": {k.split(".", 1)[1]: v for k, v in f.uncertainty().items()
                            if k.startswith(name + ".")},
            "explained_fraction": float(1.0 - f.rss / base.rss),
            "delta_bic": float(f.bic - base.bic),
            "on_bound": f.on_bound({name}),
            "residual_rms_over_noise": f.rms,
            "residual_by_channel": residual_stats(f, problem),
            "converged": f.success,
        })
    verdict = _verdict(problem, base, ranked, names, workers, progress, tuple(refit))
    # what the residual left after the best chain looks like (SPEC §8.2)
    end = verdict.pop("_chain_fit", base)
    progress("residual signature")
    signature = residual_signature(problem, end.spec, consistent(end, problem), CONSISTENT_RMS,
                                   WHITE_LAG1, baseline=spec)
    return {
        "noise": {k: float(v) for k, v in problem.noise.items()},
        "baseline_rms_over_noise": float(np.sqrt(rss_given / problem.n)),
        "baseline_residual": residual_stats(base, problem),
        "candidates": cands,
        "verdict": verdict,
        "residual_signature": signature,
        "_fits": {"baseline": base, **{n: f for n, f in ranked}},
        "_problem": problem,
        "_chain_spec": end.spec,
    }


def _verdict(problem, base, ranked, names, workers, progress, refit=()):
    best_name, best = ranked[0]
    d_best = best.bic - base.bic
    if d_best > SIGNIFICANT:
        why = ("no candidate is significant (best " f"{best_name}: ΔBIC {d_best:.1f} > "
               f"{SIGNIFICANT:g})")
        if base.rms <= CONSISTENT_RMS:
            why += "; the model already fits to the noise"
        return {"missing_effect": None, "confidence": "none", "reason": why}
    failures = []
    if len(ranked) > 1 and ranked[1][1].bic - best.bic < 10.0:
        failures.append(f"not separated from {ranked[1][0]} (ΔBIC gap "
                        f"{ranked[1][1].bic - best.bic:.1f} < 10)")
    bound = best.on_bound({best_name})
    if bound:
        failures.append(f"fitted on a bound: {', '.join(bound)}")
    chain = [best_name]
    complete = consistent(best, problem)
    cur = best
    # greedy continuation: refit every remaining candidate jointly with the chain so far (an
    # effect insignificant alone can matter once another is in: muscle after seat coupling)
    remaining = [n for n, _ in ranked[1:]]
    depth = 0
    while not complete and remaining and depth < GREEDY_DEPTH:
        depth += 1
        progress(f"completeness: searching greedily after {' + '.join(chain)}")
        more = _fit_all(problem, cur.spec, remaining, workers, progress, refit + tuple(chain))
        nxt, nf = min(more.items(), key=lambda kv: kv[1].bic)
        if nf.bic - cur.bic > SIGNIFICANT:
            break
        chain.append(nxt)
        remaining.remove(nxt)
        cur = nf
        complete = consistent(cur, problem)
    if not complete:
        failures.append(f"partly explained by {best_name}; something outside the library "
                        f"remains (residual {cur.rms:.2f}× noise after "
                        f"{' + '.join(chain)})")
    if failures:
        return {"missing_effect": best_name, "confidence": "ambiguous",
                "reason": "; ".join(failures), "greedy_chain": chain, "_chain_fit": cur}
    return {"missing_effect": best_name, "confidence": "high",
            "reason": f"ΔBIC {d_best:.1f}; residual consistent with noise after "
                      f"{' + '.join(chain)} ({cur.rms:.2f}× noise)", "greedy_chain": chain,
            "_chain_fit": cur}
