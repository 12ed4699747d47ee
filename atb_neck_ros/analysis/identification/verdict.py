"""The verdict's two questions, answered apart (docs/design.md §7.1, docs/diagnosis.md).

1. *Which library effect is next, and how sure?* — ``missing_effect`` and ``confidence``. The
   named effect's evidence against the baseline, against every other candidate and against
   every rival outside the library (`alternatives`), each a ΔBIC whose likelihood part is
   divided by a noise scale c (`diagnosis.adjusted_dbic`). When the chain after the effect is
   complete (`completeness.consistent`) the residual is the noise and c is the noise's own
   (`diagnosis.robust`: the head sensors' white noise and the drive's through the model).
   When it is not, the residual is not that noise and the evidence is scaled by what the
   record actually leaves after the best fit: the quasi-likelihood sandwich of
   `misfit_scale` (White 1982, Econometrica 50:1; the residual's own variance and colour).
   Either way `high` needs the same four things: ΔBIC ≤ −10, ≥ 10 better than the runner-up
   and than each outside rival, no fitted parameter on a bound, and the effect carrying
   the chain it starts (`chain_failures`).
2. *Is anything left?* — ``complete`` with ``complete_reason`` (`completeness_answer`): the
   residual after the chain the verdict reached is consistent with the noise on every
   channel. It no longer decides the first answer: on a processed real record the residual
   never reaches a 0.01 G floor, and a clear next step is still a clear next step.

An effect that only mimics physics outside the library leaves a residual that is large,
structured and correlated over many samples; its scale c after the fit is then large (few
effective samples), and the mimic's evidence shrinks with it. The bounds are the contract's
BIC ones (Kass & Raftery 1995, JASA 90:773: |ΔBIC| ≥ 10 "very strong"), applied on a scale
under which the LR has the distribution they assume; none is tuned on our records.
"""

from __future__ import annotations

import numpy as np

SIGNIFICANT = -10.0          # ΔBIC against the baseline, and the gap to the runner-up
SEPARATED = 10.0
MIN_SIZE = 1.0               # an addition's explained part, RMS in noise floors (see below)
BARTLETT = 1.1447            # Andrews 1991, Econometrica 59:817, eq. (6.2): S* = 1.1447 (α̂ n)^⅓


def lr_scale(A, B, tested) -> float:
    """The mean eigenvalue of (A_ψψ)⁻¹ (ABA)_ψψ over the tested parameters ψ: the LR for ψ
    with the other parameters profiled out is Σ λⱼ χ²₁ over those eigenvalues (Rotnitzky &
    Jewell 1990, Biometrika 77:485, §2; Kent 1982, Biometrika 69:19). With every parameter
    tested it is tr(BA)/k; with nuisance parameters it leaves out their directions — a
    joint refit's pitch joint passes the drive's x noise into the pitch rate, which says
    nothing about the helmet added beside it."""
    idx = np.asarray(tested)
    S = (A @ B @ A)[np.ix_(idx, idx)]
    a = A[np.ix_(idx, idx)]
    try:
        lam = np.linalg.eigvals(np.linalg.pinv(a) @ S).real
    except np.linalg.LinAlgError:
        return 1.0
    rank = max(int(np.linalg.matrix_rank(a)), 1)
    return float(np.sort(lam)[::-1][:rank].mean())


def andrews_lags(g) -> int:
    """Bartlett-kernel bandwidth for the long-run covariance of the score series ``g``
    (samples × parameters), by Andrews' AR(1) plug-in (Andrews 1991, Econometrica 59:817,
    eqs. (6.2), (6.4)): each column's AR(1) ρₐ, innovation variance σₐ²,
    α̂ = Σ 4ρₐ²σₐ⁴/((1−ρₐ)⁶(1+ρₐ)²) / Σ σₐ⁴/(1−ρₐ)⁴, S = 1.1447 (α̂ n)^⅓; lags below S.
    At most n − 1: the series has no longer lags."""
    n = len(g)
    num = den = 0.0
    for x in g.T:
        x0, x1 = x[:-1], x[1:]
        ss = float(x0 @ x0)
        if ss <= 0.0:
            continue
        rho = float(np.clip((x0 @ x1) / ss, -0.999, 0.999))
        s2 = float(np.mean((x1 - rho * x0) ** 2))
        num += 4 * rho ** 2 * s2 ** 2 / ((1 - rho) ** 6 * (1 + rho) ** 2)
        den += s2 ** 2 / (1 - rho) ** 4
    if den <= 0.0:
        return 0
    return int(min(np.ceil(BARTLETT * (num / den * n) ** (1 / 3)), n - 1))


def long_run(g) -> np.ndarray:
    """Newey–West estimate of Var(Σₜ gₜ) for a score series ``g`` (samples × k): Γ₀ plus the
    Bartlett-weighted lags Σ (1 − j/(L+1))(Γⱼ + Γⱼᵀ), L = `andrews_lags` (Newey & West 1987,
    Econometrica 55:703; positive semi-definite by construction)."""
    L = andrews_lags(g)
    B = g.T @ g
    for j in range(1, L + 1):
        G = g[j:].T @ g[:-j]
        B += (1.0 - j / (L + 1)) * (G + G.T)
    return B


def misfit_scale(problem, fit_, tested) -> float:
    """The noise scale c of a likelihood ratio when the residual is not the noise: the
    quasi-likelihood sandwich with the score's variance estimated from the record itself.

    The BIC's n·ln(RSS/n) is the Gaussian likelihood with the variance profiled out (σ̂² =
    RSS/n of the best fit), so its LR is already divided by the residual's own *size*; what
    it still assumes is that the n samples are independent. A misspecified model's residual
    is a smooth misfit correlated over tens to hundreds of samples, so the score
    Jᵀr = Σₜ Jₜrₜ has a variance B far above its white value σ̂²JᵀJ. With A = (JᵀJ)⁻¹ and
    B = `long_run` of the scores gₜ = Jₜrₜ (the channels of one time stamp summed when they
    share their stamps, so their cross-correlation counts) over σ̂², the LR for the tested
    parameters is Σ λⱼ χ²₁ with λ the eigenvalues of `lr_scale` (White 1982, Econometrica
    50:1, Thm 3.2; Kent 1982): c = their mean. Under a correct model c ≈ 1. Returns
    max(c, 1): a misfit never makes the evidence stronger than the noise would."""
    J = getattr(fit_, "jac", None)
    if J is None or J.ndim != 2 or J.shape[0] != problem.n or fit_.n <= fit_.k:
        return 1.0
    r = problem.residual(fit_.spec)
    s2 = float(r @ r) / (fit_.n - fit_.k)
    if not s2 > 0:
        return 1.0
    g = J * r[:, None]
    stamps = [tm for _, tm, *_ in problem.chans]
    same = all(len(t) == len(stamps[0]) and np.array_equal(t, stamps[0]) for t in stamps)
    blocks, i = [], 0
    for t in stamps:
        blocks.append(g[i:i + len(t)])
        i += len(t)
    B = long_run(sum(blocks)) if same else sum(long_run(b) for b in blocks)
    A = np.linalg.pinv(J.T @ J)
    return max(lr_scale(A, B / s2, tested), 1.0)


def adjusted_dbic(d_bic: float, k: int, n: int, lr_scale: float) -> float:
    """ΔBIC = −LR + k·ln n with the likelihood ratio LR divided by its noise scale c
    (`diagnosis.robust`, `misfit_scale`). The contract's −10 then means what it says under
    the record's actual noise."""
    return (d_bic - k * np.log(n)) / lr_scale + k * np.log(n)


def chain_failures(problem, base, best, steps, complete) -> list:
    """Why the chain after the named effect may not let it be named with confidence.

    ``steps``: [(name, fit before, fit after)] of the greedy additions. The verdict names the
    chain's first effect, so it must rest on that effect:

    - it explains at least half of what the whole chain explains (RSS_base − RSS_best ≥
      ½ (RSS_base − RSS_chain)): otherwise the record is mostly explained by the others and
      the name is an accident of the search order (whether or not the chain completes);
    - when the chain completes, every addition is significant by itself against the chain
      before it (ΔBIC ≤ −10), off its bounds, and of non-negligible size: the part of the
      residual it explains, √(ΔRSS/n) in noise floors, is at least MIN_SIZE = 1, i.e. the
      addition changes the prediction by as much as the noise per sample. Below that an
      addition is fitting structure at the noise level; any flexible effect can do that to
      out-of-library residue of that size (a 0.13 kg helmet "completing" a wrong muscle
      fit), and a real second effect that small cannot be told apart from it — so the
      verdict stays ambiguous rather than confident."""
    out = []
    if steps and (base.rss - best.rss) < 0.5 * (base.rss - steps[-1][2].rss):
        out.append(f"the named effect explains less than half of what the chain "
                   f"{' + '.join(s[0] for s in steps)} adds to it")
    for name, before, after in steps if complete else ():
        size = np.sqrt(max(before.rss - after.rss, 0.0) / problem.n)
        if size < MIN_SIZE:
            out.append(f"{name} completes the chain with a negligible part "
                       f"({size:.2f} noise floors RMS < {MIN_SIZE:g})")
        bound = after.on_bound({name})
        if bound:
            out.append(f"{name} completes the chain on a bound: {', '.join(bound)}")
    return out


def _tested(fit_, base):
    """Indices of the parameters of ``fit_`` the baseline lacks (the candidate's own)."""
    return [i for i, (name, _) in enumerate(fit_.free)
            if name not in base.spec.effects] or list(range(fit_.k))


def scales(problem, base, ranked, rob, complete) -> dict:
    """The noise scale c of each of the best two candidates' evidence (module docstring):
    the noise's own (`diagnosis.robust`) when the chain completes, else the larger of that
    and the misfit's (`misfit_scale`, of the candidate's own fit)."""
    out = {}
    for name, f in ranked[:2]:
        c = rob[name]["lr_scale"]
        out[name] = c if complete else max(c, misfit_scale(problem, f, _tested(f, base)))
    return out


def separation_failures(base, ranked, rob, alts, c, measurement) -> list:
    """The named effect against the runner-up and each rival outside the library, on the
    scales ``c`` (`scales`). The gap to the runner-up takes the larger of the two scales; a
    runner-up not significant by itself (its own ΔBIC, its own scale) and SEPARATED behind
    the named one on that scale is no rival: a large noise scale of a poor fit (c ≈ 4 000
    for a muscle bound at its K_m limit beside a refit pitch joint) must not hide a ΔBIC −19
    helmet behind an insignificant +27. A measurement effect named is an outside rival
    itself, so the rivals are not held against it."""
    (best_name, best), out = ranked[0], []
    c_best = c[best_name]
    d_best = adjusted_dbic(best.bic - base.bic, best.k - base.k, best.n, c_best)
    if len(ranked) > 1:
        second, f2 = ranked[1]
        gap = adjusted_dbic(f2.bic - best.bic, f2.k - best.k, best.n,
                            max(c_best, c[second]))
        d_second = adjusted_dbic(f2.bic - base.bic, f2.k - base.k, best.n, c[second])
        if d_second > SIGNIFICANT and d_second - d_best >= SEPARATED:
            gap = max(gap, d_second - d_best)
        if gap < SEPARATED:
            out.append(f"not separated from {second} (ΔBIC gap {gap:.1f} < {SEPARATED:g})")
    for alt in () if measurement else alts:
        gap = adjusted_dbic(alt["bic"] - best.bic, alt["k"] - best.k, best.n, c_best)
        if gap < SEPARATED:
            out.append(f"not separated from {alt['label']} (outside the library; "
                       f"ΔBIC gap {gap:.1f} < {SEPARATED:g})")
    return out


def decide(problem, base, ranked, rob, alts, measurement, chain_end) -> dict:
    """The first answer, given the greedy chain ``chain_end`` = (chain, steps, fit, stats,
    complete) the diagnosis reached after the named (best-ranked, significant) effect.
    ``high`` needs: ΔBIC ≤ −10 on its scale (`scales`), separated from the runner-up and
    the outside rivals (`separation_failures`), no fitted parameter on a bound, and the
    chain resting on it (`chain_failures`); ``ambiguous`` otherwise. Whether anything is
    left is the second answer (`completeness_answer`), reported beside it."""
    chain, steps, cur, st, complete = chain_end
    best_name, best = ranked[0]
    c = scales(problem, base, ranked, rob, complete)
    d_best = adjusted_dbic(best.bic - base.bic, best.k - base.k, best.n, c[best_name])
    failures = []
    if d_best > SIGNIFICANT:
        failures.append(f"significant only on the noise's scale: ΔBIC {d_best:.1f} > "
                        f"{SIGNIFICANT:g} on the misfit's (c {c[best_name]:.3g})")
    failures += separation_failures(base, ranked, rob, alts, c, measurement)
    bound = best.on_bound({best_name})
    if bound:
        failures.append(f"fitted on a bound: {', '.join(bound)}")
    failures += chain_failures(problem, base, best, steps, complete)
    completeness = {"chain": chain, "by_channel": st, "consistent": bool(complete)}
    out = {"missing_effect": best_name, "greedy_chain": chain, "completeness": completeness,
           "evidence_scale": c[best_name],
           "evidence_scale_kind": "noise" if complete else "misfit"}
    if failures:
        return {**out, "confidence": "ambiguous", "reason": "; ".join(failures)}
    if complete:
        why = (f"ΔBIC {d_best:.1f}; residual consistent with the noise floor on every channel "
               f"after {' + '.join(chain)} (" + ", ".join(
                   f"{k} {v['rms_over_noise']:.2f}×" for k, v in st.items()) + ")")
    else:
        why = (f"ΔBIC {d_best:.1f} on the misfit's scale (c {c[best_name]:.3g}: the residual "
               f"after {best_name} is not the noise), separated from every rival")
    return {**out, "confidence": "high", "reason": why}


def completeness_answer(verdict) -> tuple:
    """The verdict's second question, apart from the first (which effect is next, how sure):
    is anything left? (complete, reason): true when the residual after the chain the verdict
    reached is consistent with the noise floor on every channel (`completeness.consistent`)."""
    comp = verdict.get("completeness", {})
    chain = " + ".join(comp.get("chain") or []) or "nothing added"
    st = comp.get("by_channel") or {}
    if comp.get("consistent"):
        return True, (f"after {chain} the residual is consistent with the noise floor on "
                      f"every channel")
    left = [f"{k} {v['rms_over_noise']:.3g}× floor" for k, v in st.items()
            if not v.get("consistent", True)]
    return False, (f"after {chain} the residual is not the noise: {', '.join(left)}" if left
                   else f"after {chain} the residual is not the noise")


CHANNEL_WORDS = {"head_fz": "head z", "head_fx": "head x", "head_rate": "head pitch rate"}


def unexplained(st) -> str:
    """What a residual that fails completeness holds, for a sentence: the floors left (all
    channels, sample-weighted, RMS) and the channels carrying them, largest first."""
    tot = sum(v["n"] * v["rms_over_noise"] ** 2 for v in st.values())
    n = sum(v["n"] for v in st.values())
    bad = sorted((k for k, v in st.items() if not v["consistent"]),
                 key=lambda k: -st[k]["n"] * st[k]["rms_over_noise"] ** 2)
    share = ", ".join(f"{CHANNEL_WORDS.get(k, k)} {st[k]['rms_over_noise']:.1f}× "
                      f"({100 * st[k]['n'] * st[k]['rms_over_noise'] ** 2 / tot:.0f} %)"
                      for k in bad)
    return f"{np.sqrt(tot / n):.1f}× the floor, mostly {share}"


def verdict_words(v) -> str:
    """The verdict as a person reads it: "head_pitch (high)", "no library effect named
    (ambiguous)", "none (the model explains the data)"."""
    if v["missing_effect"] is not None:
        return f"{v['missing_effect']} ({v['confidence']})"
    if v["confidence"] == "none":
        return "none (the model explains the data)"
    return f"no library effect named ({v['confidence']})"
