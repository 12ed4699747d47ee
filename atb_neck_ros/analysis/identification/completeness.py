"""Is a model complete? Its residual, channel by channel, against what a correct model leaves.

docs/design.md §7.2. Under a correct model the residual (predicted − measured) of a channel is

    r = d − e,   d = the drive sensor's noise carried through the model,  e = the head sensor's

and nothing else. Both parts are known well enough to simulate: e is stationary, its variance
and colour measured by the measured channel in the quiet segment before impact (the subject at
rest: the channel is the sensor's noise); d is not stationary — the model's transfer from drive
to head changes during the impact (the slip hardens, a muscle switches on, a pitch joint
swings), and through the slow slip mode it is correlated over tens of samples — but it is the
model's own response to white drive noise of the quiet segment's σ, so it is simulated by
Monte Carlo (`drive_noise_responses`, the same draws as the sandwich of `diagnosis.robust`).
Each test compares the record's statistic with the same statistic computed the same way on
NULL_DRAWS simulated records of that null (a parametric bootstrap). The residual floor of docs/design.md
§7.2 (the quiet residual, both parts together) still whitens the fits and is reported.

A fixed bound from the quiet segment alone (the F quantile of the residual floor, a portmanteau
over 10 lags against the floor's colour) assumed the residual during impact to be the quiet
segment's noise. With a drive σ twice the head's it is not: a correct muscle model's head-z
residual variance is 1.33× the quiet one once the muscle stiffens the slip, and the drive part
through the slow slip mode is correlated over tens of samples, so the floor's 10 lags and its
few effective samples (a 150 ms quiet segment) understated the spread of both statistics. The
test here divides by the head noise measured where it is best measured (the measured channel
at rest: ν ≈ 180 for a white sensor) plus the drive part the model predicts, which has far
more power than dividing by the residual floor, whose drive part has only a few degrees of
freedom.
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
from scipy import stats
from scipy.linalg import solve_toeplitz
from scipy.signal import lfilter

from .fitting import PENALTY, floors_for

ALPHA = 0.01                 # false-alarm rate per record of the completeness test
NULL_DRAWS = 128             # simulated records of the null per model judged: the bounds use
                             # their mean and variance, the latter to √(2/127) ≈ 13 %
_BURN = 200                  # samples discarded while the simulated head noise's filter starts


def drive_noise_responses(problem, spec, draws: int, seed: int = 0) -> list:
    """``draws`` responses of the whitened residual (`Problem.residual`) under ``spec`` to white
    drive noise of the quiet segment's σ per axis: residual(drive + noise) − residual(drive).
    Drawn in sequence from ``seed`` and cached on the problem per spec, so the first k of a
    longer run are a run of k (the sandwich of `diagnosis.robust` uses the first 24, the
    completeness test more)."""
    cache = problem.__dict__.setdefault("_noise_responses", {})
    key = (repr(spec), seed)
    if key not in cache:
        cache[key] = (np.random.default_rng(seed), [])
    rng, have = cache[key]
    sd = np.asarray(problem.drive_noise, float)
    if len(have) < draws and not np.any(sd > 0):
        have += [np.zeros(problem.n)] * (draws - len(have))
    elif len(have) < draws:
        base = problem.residual(spec)
        tries = 0
        while len(have) < draws and tries < 4 * draws:
            tries += 1
            noise = rng.normal(0.0, 1.0, problem.f.shape) * sd
            r = replace(problem, f=problem.f + noise).residual(spec)
            if not np.any(r == PENALTY):         # PENALTY: the model rejected this draw
                have.append(r - base)
    return have[:draws]


def _acov(x, lags):
    """Autocovariance (biased, about each row's mean) of the rows of ``x`` at ``lags``."""
    c = x - x.mean(axis=-1, keepdims=True)
    n = c.shape[-1]
    return np.stack([np.sum(c[..., k:] * c[..., :n - k], axis=-1) / n for k in lags], axis=-1)


def _acf(x, K):
    """Autocorrelation of the rows of ``x`` at lags 1..K."""
    a = _acov(x, range(K + 1))
    return a[..., 1:] / np.where(a[..., :1] > 0, a[..., :1], 1.0)


def _stationary(rng, acov, m, n):
    """``m`` records of ``n`` samples of a stationary Gaussian process with autocovariance
    ``acov`` (lags 0..K): the AR(K) of Yule–Walker driven by white noise; white of variance
    acov[0] when those K lags are not a valid autocovariance (estimation noise)."""
    if len(acov) > 1:
        try:
            phi = solve_toeplitz(acov[:-1], acov[1:])
            v = float(acov[0] - phi @ acov[1:])
            if v > 0 and np.all(np.abs(np.roots(np.r_[1.0, -phi])) < 1.0):
                w = rng.normal(0.0, np.sqrt(v), (m, n + _BURN))
                return lfilter([1.0], np.r_[1.0, -phi], w, axis=1)[:, _BURN:]
        except (np.linalg.LinAlgError, ValueError):
            pass
    return rng.normal(0.0, np.sqrt(acov[0]), (m, n))


def _pearson3(x, alpha) -> float:
    """Upper ``alpha`` quantile of the draws ``x`` of a quadratic form by Pearson's
    three-moment χ² approximation: x ≈ m + s·(χ²_ν − ν)/√(2ν), ν = 8/γ² with m, s, γ the draws'
    mean, SD and skewness (Pearson 1959, Biometrika 46:364; Imhof 1961, Biometrika 48:419).
    The two-moment (Satterthwaite) bounds below are too light-tailed where the statistic is a
    near-constant part plus a few-dof one — a fitted model's residual: the fit absorbs most of
    the slow drive part, leaving the head sensor's many-dof noise and a few-dof remainder (a
    correct helmet + head-pitch chain, fitted, was called incomplete in 3 of 30 held-out
    records at the two-moment bounds). The bounds use the larger of the two."""
    m, sd = float(np.mean(x)), float(np.std(x, ddof=1))
    g = float(stats.skew(x, bias=False)) if sd > 0 else 0.0
    if not g > 0.05:
        return m + sd * float(stats.norm.ppf(1 - alpha))
    nu = 8.0 / (g * g)
    return m + sd * (float(stats.chi2.ppf(1 - alpha, nu)) - nu) / np.sqrt(2.0 * nu)


def residual_stats(fit_, problem, draws: int = NULL_DRAWS, seed: int = 0) -> dict:
    """Per channel: the residual of ``fit_.spec`` against what a correct model leaves, two tests.

    The null, per channel: r* = e* + d*, e* the head sensor's noise — a stationary Gaussian
    process with the autocovariance (lags 0..K, K = 10 or fewer for a short quiet segment) of
    the *measured* channel in the quiet segment, where the subject is at rest so the channel is
    the sensor's noise alone (its colour included: a filtered sensor is not structure) — and
    d* one Monte Carlo draw of the drive noise through the model (`drive_noise_responses`).
    Each draw re-estimates the head noise from its own simulated quiet segment, as the record
    does, and scales its drive part by a χ²_ν/ν factor (ν = the quiet drive samples behind
    the drive σ, less one), so both estimates' own uncertainty is in the null. From NULL_DRAWS
    draws:

    - variance: V = mean(r²) / (s_e² + v_d), s_e² the quiet measured variance, v_d the draws'
      mean drive part over the window. Under the null V is a ratio of two quadratic forms in
      Gaussian noise, each ≈ a scaled χ² (Satterthwaite: ν = 2·mean²/variance of each, from
      the draws), so V ≈ μ·F(ν₁, ν₂) with μ the draws' mean V. Bound: that F quantile at
      1 − α′; one-sided (a residual below the noise is over-fitting, not a missing effect).
    - colour: δ = ρ̂(r) − ρ̂(quiet), the autocorrelations at lags 1..K of the window's residual
      less those of the quiet measured channel: zero in expectation for stationary noise of
      any colour, shifted by the drive part. Taken given the magnitude: δ is regressed on V
      over the draws (a draw with more drive noise than usual has both a larger V and more
      low-frequency colour; the variance test judges the magnitude, so the two tests are
      nearly independent), and Q = Σₖ (δₖ − δ̂ₖ(V))² / sₖ², sₖ the regression's residual SD
      (the record's prediction error scaled by √(1 + x₀ᵀ(XᵀX)⁻¹x₀), the draws' residuals
      studentised by √(1 − h), so both have the regression's variance), is compared with the
      same Q over the draws: a scaled χ² matched to their mean and variance (Satterthwaite).
      Bound: its quantile at 1 − α′. A structured residual (a ring, a slow drift) moves every
      lag; lag 1 alone is reported as ``lag1``.

    α′ = ALPHA / (2 · channels) (Bonferroni over both tests on every channel): a correct
    model is called incomplete in at most ALPHA = 1 % of records (measured: 0 of 72 held-out
    records of correct models, drive σ 1× and 2× the head's; `test_completeness`). That error
    costs an "ambiguous"; a smaller α buys it with power against out-of-library structure.

    ``rms_over_noise`` stays the residual's RMS over the residual floor σ̂ (what the fits
    minimise, docs/design.md §7.2); ``variance_ratio`` is V, ``variance_expected`` μ."""
    cache = problem.__dict__.setdefault("_stats", {})
    key = _key(fit_, draws, seed)
    if key not in cache:
        cache[key] = _residual_stats(fit_.spec, problem, draws, seed, _jacobian(fit_, problem))
    return cache[key]


def _jacobian(fit_, problem):
    """The fit's Jacobian of the whitened residual (n × k) when it has one over the whole
    record, else None (a model taken as given: nothing of the noise was fitted)."""
    J = getattr(fit_, "jac", None)
    return J if J is not None and J.ndim == 2 and J.shape[0] == problem.n else None


def _key(fit_, draws=NULL_DRAWS, seed=0):
    free = tuple(f"{n}.{p.name}" for n, p in getattr(fit_, "free", ()) or ())
    return (repr(fit_.spec), free, draws, seed)


def store_stats(problem, fit_, st):
    """Put `residual_stats` of ``fit_`` computed elsewhere (a fit worker) into the problem's
    cache, under the key `residual_stats` looks up with its defaults."""
    problem.__dict__.setdefault("_stats", {})[_key(fit_)] = st


def _fitted(stars, J):
    """What least squares leaves of noise draws ``stars`` (draws × n, whitened) when the k
    parameters of J were fitted to them: (I − H)·r, H = J(JᵀJ)⁻¹Jᵀ, the residual of the fit
    linearised about the optimum (Seber & Wild, Nonlinear Regression, 1989, §2.1.3)."""
    if J is None:
        return stars
    A = np.linalg.pinv(J.T @ J)
    return stars - (stars @ J) @ A @ J.T


def _residual_stats(spec, problem, draws, seed, J=None):
    r = problem.residual(spec)
    floors = floors_for(problem, spec)
    resp = drive_noise_responses(problem, spec, draws, seed)
    if len(resp) < draws // 2:    # the model rejects noisy drives: judged on head noise alone
        resp = [np.zeros(problem.n)] * draws
    draws = len(resp)
    rng = np.random.default_rng(seed + 1)
    a1 = ALPHA / (2 * len(problem.chans))
    nu_d = float(problem.drive_noise_dof)
    # the measured channels at rest (`make_problem` always builds the quiet problem)
    quiet = {name: meas for name, _, meas, _ in problem.quiet.chans}
    # the null's draws per channel (SI): e* the head noise (its quiet part and its window
    # part), d* the drive noise through the model scaled by the drive σ's own uncertainty
    parts, i = [], 0
    for name, tm, _, sigma in problem.chans:
        n = len(tm)
        fl = floors[name]
        seg = r[i:i + n] * sigma                               # SI
        d = np.array([x[i:i + n] for x in resp]) * sigma
        i += n
        head_q = quiet[name]
        nq = len(head_q)
        K = max(1, min(len(fl.acf), nq // 5, n // 5))
        acov_e = _acov(head_q, range(K + 1)) * nq / max(nq - 1, 1)
        e = _stationary(rng, acov_e, draws, n + nq)
        v_d = float(np.mean(d * d))                  # the drive part, mean over the window
        # the drive σ is itself estimated (ν samples): the true one differs from it by a
        # χ²_ν/ν factor in variance, so each draw's drive part is scaled by one such factor
        g = rng.chisquare(nu_d, draws) / nu_d if nu_d > 0 else np.ones(draws)
        parts.append((name, sigma, fl, seg, head_q, K, v_d, e[:, :nq],
                      d * np.sqrt(g)[:, None] + e[:, nq:]))
    # a fitted model's residual is what the fit left of the noise: the draws go through the
    # same linearised fit (its parameters absorb some of the slow drive part, which a null
    # taken at fixed parameters would count as missing colour)
    if J is not None:
        whole = _fitted(np.concatenate([st / sg for _, sg, *_, st in parts], axis=1), J)
        i = 0
        for k, (*head, star_s) in enumerate(parts):
            n = star_s.shape[1]
            parts[k] = (*head, whole[:, i:i + n] * head[1])
            i += n
    return {name: _channel_test(seg, fl, head_q, K, v_d, star_q, star_s, a1)
            for name, sigma, fl, seg, head_q, K, v_d, star_q, star_s in parts}


def _channel_test(seg, fl, head_q, K, v_d, star_q, star_s, a1) -> dict:
    """One channel's two tests against the null's draws (``star_q`` quiet, ``star_s`` in the
    window): the variance ratio against its F-type bound, and the residual's colour given
    its magnitude (a portmanteau of the autocorrelation differences) against its χ²-type
    bound; both at the Bonferroni level ``a1``."""
    draws = star_s.shape[0]
    n = len(seg)
    num = np.mean(star_s ** 2, axis=1)
    den = star_q.var(axis=1, ddof=1) + v_d
    # the record: its mean square against the head noise (quiet) + the drive part
    ratio = float(np.mean(seg * seg) / max(float(np.var(head_q, ddof=1)) + v_d, 1e-300))
    nu1 = 2.0 * num.mean() ** 2 / max(num.var(ddof=1), 1e-300)
    nu2 = 2.0 * den.mean() ** 2 / max(den.var(ddof=1), 1e-300)
    # E[V] ≈ scale · E[F(ν₁, ν₂)]: the F quantile times the ratio of the means
    mu = float(num.mean() / max(den.mean(), 1e-300))
    v_star = num / np.maximum(den, 1e-300)
    v_crit = max(mu * float(stats.f.ppf(1 - a1, nu1, nu2)), _pearson3(v_star, a1))
    # colour given magnitude: δ regressed on the draws' V (more drive noise than usual
    # raises both; the variance test already judges the magnitude)
    delta = _acf(seg, K) - _acf(head_q, K)
    deltas = _acf(star_s, K) - _acf(star_q, K)
    X = np.c_[np.ones(draws), v_star]
    coef, *_ = np.linalg.lstsq(X, deltas, rcond=None)
    res = deltas - X @ coef
    sd = np.sqrt(np.sum(res * res, axis=0) / (draws - 2)) + 1e-12
    # out of sample on both sides: the record's prediction error has variance
    # s²(1 + x₀ᵀ(XᵀX)⁻¹x₀), a draw's residual s²(1 − h): both scaled to s²
    XtX = np.linalg.pinv(X.T @ X)
    x0 = np.array([1.0, ratio])
    h = np.einsum("ij,jk,ik->i", X, XtX, X)
    dev = (delta - x0 @ coef) / np.sqrt(1.0 + x0 @ XtX @ x0)
    t2 = float(np.sum((dev / sd) ** 2))
    studentised = res / np.sqrt(np.maximum(1.0 - h, 1e-12))[:, None]
    null_q = np.sum((studentised / sd) ** 2, axis=1)
    scale = null_q.var(ddof=1) / (2.0 * null_q.mean())
    t2_crit = max(scale * float(stats.chi2.ppf(1 - a1, 2.0 * null_q.mean() ** 2
                                               / null_q.var(ddof=1))),
                  _pearson3(null_q, a1))
    return {"rms_over_noise": float(np.sqrt(np.mean(seg * seg)) / fl.sigma),
            "lag1": float(_acf(seg, 1)[0]),
            "floor": fl.sigma, "n": n,
            "variance_ratio": ratio, "variance_expected": mu,
            "variance_bound": v_crit,
            "portmanteau": t2, "portmanteau_bound": t2_crit,
            "consistent": bool(ratio <= v_crit and t2 <= t2_crit)}


def consistent(fit_, problem, st=None) -> bool:
    """Completeness: every channel passes both tests of `residual_stats`. Per channel, never
    pooled: white channels would otherwise dilute a structured one."""
    st = st or residual_stats(fit_, problem)
    return all(v["consistent"] for v in st.values())


def structured_channels(problem, spec, st=None) -> list:
    """Channels whose residual under ``spec`` fails a completeness test of `residual_stats`
    (what the residual signature describes, docs/design.md §7.3)."""
    st = st or residual_stats(SimpleNamespace(spec=spec), problem)
    return [name for name, v in st.items() if not v["consistent"]]
