"""A population model of the neck from many subjects' fits (thesis §7.2: "average spring and
damping characteristics ... for typical air crew personnel").

The two-stage model. Stage 1 (the fits, ``analysis/identification/fitting.py``) gives each subject
i an estimate y_i of its parameters with covariance C_i. Stage 2:

    y_i = θ_i + e_i,   e_i ~ N(0, C_i)          (estimation error, known from stage 1)
    θ_i = X_i b + η_i, η_i ~ N(0, Ω)            (the population: mean, covariates, spread)

so y_i ~ N(X_i b, Ω + C_i): a subject's estimation error is *not* counted as population
spread. This is the linear-Gaussian two-stage model of Davidian & Giltinan (1995, "Nonlinear
Models for Repeated Measurement Data", §5.3), with C_i the stage-1 asymptotic covariance.

**Scale.** Stiffness and damping are positive and their spread over people is multiplicative
(they scale with size; the stage-1 σ grow with the value), so such a parameter is modelled as
ln(value): y_i = ln θ̂_i with C_i mapped by the delta method, C_log = C / (θ θᵀ). The
population "mean" reported in the parameter's unit is exp(b): the geometric mean, the
median subject ("typical aircrew"); the SD is that of ln θ (≈ the coefficient of variation).
A signed parameter (a neutral angle θ0, whose range admits negative values: ``Param.lower <
0``) has no logarithm and no multiplicative spread: it is modelled as it is (scale
"linear"), its mean the arithmetic mean and its SD in its own unit (:func:`to_scale`).

**Estimators and intervals, per parameter** (the marginal model y_ij ~ N(x_i b_j, ω_j² +
C_i,jj) is exact: a Gaussian's marginal). This is the random-effects meta-analysis model, and
its small-sample methods apply as they are:

* ω² by Paule & Mandel (1982, J Res Natl Bur Stand 87:377): the ω² at which the generalised
  Q statistic Q(ω²) = Σ w_i (y_i − x_i b̂)², w_i = 1/(ω² + C_i,jj), equals its expectation
  N − p; 0 when Q(0) < N − p (no spread beyond the estimation error). Recommended among the
  τ² estimators by Veroniki et al. (2016, Res Synth Methods 7:55).
* its interval by the Q-profile method (Viechtbauer 2007, Stat Med 26:37): Q(ω²) at the true
  ω² is χ²(N − p) *exactly* (given C_i), and Q decreases in ω², so {ω² : χ²_{0.025} ≤ Q(ω²) ≤
  χ²_{0.975}} has exact 95 % coverage; when Q(0) < χ²_{0.025} the interval is [0, 0] and when
  Q(0) < χ²_{0.975} it starts at 0. The Paule–Mandel estimate always lies inside it.
* the mean b (and covariate slopes) by weighted least squares at ω̂², with the Hartung–Knapp
  (2001, Stat Med 20:3875) / Sidik–Jonkman (2002, Stat Med 21:3153) variance
  q·(XᵀWX)⁻¹, q = max(1, Q(ω̂²)/(N − p)), and Student t(N − p) quantiles: near-nominal coverage with
  few subjects where the plain normal interval is too narrow.

**Between-parameter correlation**: the global two-stage (GTS) EM of Steimer et al. (1984,
Drug Metab Rev 15:265; Davidian & Giltinan 1995 §5.3.2) for the full Ω on ln θ, which
accounts for the full C_i; its correlation with an interval from a parametric bootstrap
(percentile; y*_i ~ N(b̂, Ω̂ + C_i)), wide with nine subjects. The population covariance
used to draw subjects is D R D (D the Paule–Mandel SDs, R the GTS correlation).

**Covariates** (ln stature, ln body mass relative to L7's) are kept for a parameter only if
they lower its leave-one-subject-out prediction error (:func:`select_covariates`).

Plain functions over arrays; no files, no ROS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, stats

LEVEL = 0.95
METHOD = ("two-stage: per-subject fits (stage 1, Jacobian covariance), then on ln(value) "
          "Paule-Mandel between-subject variance with Q-profile intervals (Viechtbauer 2007), "
          "Hartung-Knapp t intervals for the mean, GTS EM correlation (Steimer et al. 1984; "
          "Davidian & Giltinan 1995 §5.3) with a parametric bootstrap interval")


# -- one parameter ------------------------------------------------------------------------
def _design(n, x):
    """N×p design: intercept, then the covariate columns of ``x`` (N×m or None)."""
    X = np.ones((n, 1))
    if x is not None and np.size(x):
        X = np.c_[X, np.asarray(x, float).reshape(n, -1)]
    return X


def q_stat(y, s2, tau2, X) -> tuple:
    """(Q, b̂, (XᵀWX)⁻¹) at between-subject variance ``tau2``: weighted least squares with
    w_i = 1/(tau2 + s2_i) and Q = Σ w_i (y_i − X_i b̂)²."""
    w = 1.0 / (tau2 + s2)
    XtW = X.T * w
    A = np.linalg.inv(XtW @ X)
    b = A @ (XtW @ y)
    r = y - X @ b
    return float(np.sum(w * r * r)), b, A


def _q_root(y, s2, X, target) -> float:
    """The τ² ≥ 0 at which Q(τ²) = target (Q decreases in τ²); 0 when Q(0) ≤ target."""
    def g(t):
        return q_stat(y, s2, t, X)[0] - target
    if g(0.0) <= 0.0:
        return 0.0
    hi = max(float(np.var(y)), float(np.max(s2)), 1e-12)
    while g(hi) > 0.0:
        hi *= 4.0
        if hi > 1e12:
            return math.inf
    return float(optimize.brentq(g, 0.0, hi, xtol=1e-14, rtol=1e-12))


@dataclass(frozen=True)
class Marginal:
    """One parameter's population (ln scale): coefficients b (intercept first, then the
    covariates), their intervals, the between-subject SD and its interval, and Q."""

    b: np.ndarray
    b_ci: np.ndarray          # p×2
    sd: float
    sd_ci: tuple
    q: float
    dof: int
    cov_b: np.ndarray         # Hartung-Knapp covariance of b


def marginal(y, s2, x=None, level: float = LEVEL) -> Marginal:
    """Paule–Mandel ω², Q-profile interval, Hartung–Knapp interval for b (module docstring).
    ``y`` N estimates (ln scale), ``s2`` their variances, ``x`` N×m covariates or None."""
    y, s2 = np.asarray(y, float), np.asarray(s2, float)
    n = len(y)
    X = _design(n, x)
    dof = n - X.shape[1]
    if dof < 1:
        raise ValueError(f"{n} subjects cannot estimate {X.shape[1]} coefficients and a spread")
    tau2 = _q_root(y, s2, X, dof)
    alpha = 1.0 - level
    lo = _q_root(y, s2, X, stats.chi2.ppf(1.0 - alpha / 2, dof))
    hi = _q_root(y, s2, X, stats.chi2.ppf(alpha / 2, dof))
    q, b, A = q_stat(y, s2, tau2, X)
    # q floored at 1 (Röver et al. 2015, BMC Med Res Methodol 15:99): with ω̂² > 0 the
    # Paule-Mandel root makes q = 1 anyway; at ω̂² = 0 a q < 1 would narrow the interval
    cov_b = A * max(q / dof, 1.0)
    t = stats.t.ppf(1.0 - alpha / 2, dof)
    se = np.sqrt(np.diag(cov_b))
    return Marginal(b, np.c_[b - t * se, b + t * se], math.sqrt(tau2),
                    (math.sqrt(lo), math.sqrt(hi)), q, dof, cov_b)


# -- the correlation: GTS EM --------------------------------------------------------------
def _solve(S, B):
    """S⁻¹ B per subject; the pseudo-inverse where Ω + C_i is singular (no spread and no
    estimation error in some direction: a parameter on its bound in every subject's fit,
    whose covariance row is then 0)."""
    try:
        return np.linalg.solve(S, B)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(S) @ B


def gts_em(Y, C, iters: int = 500, tol: float = 1e-10) -> tuple:
    """Global two-stage EM (Steimer et al. 1984; Davidian & Giltinan 1995 §5.3.2) for
    y_i ~ N(μ, Ω + C_i): (μ, Ω). Written without Ω⁻¹ so that a singular Ω (no spread in some
    direction) is a fixed point, not a failure. ``Y`` N×k, ``C`` N×k×k."""
    Y, C = np.asarray(Y, float), np.asarray(C, float)
    n, k = Y.shape
    mu = Y.mean(axis=0)
    omega = np.cov(Y.T, ddof=1).reshape(k, k) if n > 1 else np.eye(k)
    omega = 0.5 * (omega + omega.T) + 1e-12 * np.eye(k)
    for _ in range(iters):
        S = omega[None] + C                                 # N×k×k
        G = _solve(S, np.broadcast_to(omega, S.shape))      # (Ω + C_i)⁻¹ Ω
        m = mu + np.einsum("nij,nj->ni", np.transpose(G, (0, 2, 1)), Y - mu)
        V = omega[None] - np.einsum("ij,njk->nik", omega, G)   # Ω − Ω (Ω + C_i)⁻¹ Ω
        mu_new = m.mean(axis=0)
        d = m - mu_new
        om_new = (d.T @ d + V.sum(axis=0)) / n
        om_new = 0.5 * (om_new + om_new.T)
        done = np.max(np.abs(om_new - omega)) < tol * (1.0 + np.max(np.abs(omega)))
        mu, omega = mu_new, om_new
        if done:
            break
    return mu, omega


def correlation_of(omega) -> np.ndarray:
    sd = np.sqrt(np.clip(np.diag(omega), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        R = omega / np.outer(sd, sd)
    R = np.clip(R, -1.0, 1.0)
    np.fill_diagonal(R, 1.0)
    return R


def bootstrap_correlation(mu, omega, C, n_boot: int = 200, seed: int = 0,
                          level: float = LEVEL):
    """Percentile interval of each GTS correlation from a parametric bootstrap
    (y*_i ~ N(μ, Ω + C_i)): k×k×2."""
    rng = np.random.default_rng(seed)
    n, k = len(C), len(mu)
    Ls = np.linalg.cholesky(omega[None] + C + 1e-15 * np.eye(k))
    reps = []
    for _ in range(n_boot):
        Ystar = mu + np.einsum("nij,nj->ni", Ls, rng.standard_normal((n, k)))
        reps.append(correlation_of(gts_em(Ystar, C, iters=200)[1]))
    reps = np.array(reps)
    a = (1.0 - level) / 2
    return np.stack([np.nanquantile(reps, a, axis=0), np.nanquantile(reps, 1 - a, axis=0)],
                    axis=-1)


# -- covariates by leave-one-subject-out ----------------------------------------------------
def loso_error(y, s2, x=None) -> float:
    """RMS of y_i − ŷ_i, ŷ_i predicted from the other subjects (their b̂ and the left-out
    subject's covariates): the leave-one-subject-out error (ln scale)."""
    y, s2 = np.asarray(y, float), np.asarray(s2, float)
    n = len(y)
    X = _design(n, x)
    err = []
    for i in range(n):
        keep = np.arange(n) != i
        m = marginal(y[keep], s2[keep], None if x is None else X[keep, 1:])
        err.append(y[i] - X[i] @ m.b)
    return float(np.sqrt(np.mean(np.square(err))))


def select_covariates(y, s2, candidates: dict) -> tuple:
    """(name or None, {name: LOSO error}) — the covariate (of ``candidates``: name -> N
    values) with the lowest leave-one-subject-out error, kept only if that is lower than
    with none. Needs N − 2 ≥ 2 subjects to try a covariate at all."""
    errs = {"none": loso_error(y, s2)}
    if len(y) >= 4:
        for name, v in candidates.items():
            v = np.asarray(v, float)
            if np.ptp(v) > 0:
                errs[name] = loso_error(y, s2, v)
    best = min(errs, key=errs.get)
    return (None if best == "none" else best), errs


# -- the population -----------------------------------------------------------------------
@dataclass
class Population:
    """The stage-2 result on each parameter's scale (ln(value), or the value for a signed
    one: ``logs``): per-parameter :class:`Marginal` (with its covariate), the GTS correlation
    and its interval, and the covariance used to draw subjects."""

    names: tuple
    marginals: dict                      # name -> Marginal
    covariates: dict                     # name -> covariate name or None
    covariate_center: dict               # covariate name -> its mean over the subjects
    correlation: np.ndarray
    correlation_ci: np.ndarray
    loso: dict = field(default_factory=dict)   # name -> {covariate or "none": scale RMS}
    logs: tuple = ()                     # per name: True = ln scale (default: all)

    def __post_init__(self):
        if not self.logs:
            self.logs = (True,) * len(self.names)

    def log_mean(self, covs: dict | None = None) -> np.ndarray:
        """The population mean subject on the model scale (ln θ, or θ where not ``logs``;
        covariates at ``covs``; default: the cohort's centre, i.e. the typical subject)."""
        out = []
        for name in self.names:
            m, c = self.marginals[name], self.covariates[name]
            v = m.b[0]
            if c is not None:
                x = (covs or {}).get(c, self.covariate_center[c])
                v += m.b[1] * (x - self.covariate_center[c])
            out.append(v)
        return np.array(out)

    def log_cov(self) -> np.ndarray:
        sd = np.array([self.marginals[n].sd for n in self.names])
        return np.outer(sd, sd) * np.nan_to_num(self.correlation, nan=0.0)


def to_log(values, cov) -> tuple:
    """(ln θ, delta-method covariance of ln θ) of an estimate θ with covariance ``cov``."""
    v = np.asarray(values, float)
    return to_scale(v, cov, np.ones(v.shape, bool))


def to_scale(values, cov, logs) -> tuple:
    """(y, C_y): ln θ where ``logs`` (delta method, J = diag(1/θ)), θ itself elsewhere (a
    signed parameter), of an estimate θ with covariance ``cov``."""
    v, logs = np.asarray(values, float), np.asarray(logs, bool)
    if np.any(v[logs] <= 0):
        raise ValueError("a parameter estimate is not positive; the log scale needs θ > 0")
    j = np.where(logs, 1.0 / np.where(logs, v, 1.0), 1.0)
    return np.where(logs, np.log(np.where(logs, v, 1.0)), v), \
        np.asarray(cov, float) * np.outer(j, j)


def from_scale(y, logs) -> np.ndarray:
    """θ of model-scale values ``y`` (exp where ``logs``); rows of ``y`` alike."""
    y = np.asarray(y, float)
    return np.where(np.asarray(logs, bool), np.exp(y), y)


def combine(estimates) -> tuple:
    """One subject's estimate from its records' (y_r, C_r) on the ln scale: the precision-
    weighted mean, its covariance (Σ C_r⁻¹)⁻¹ inflated by the Birge ratio χ²/dof when the
    records disagree by more than their C_r say (model error between records is then
    estimation error of the subject, not spread of the population; Birge 1932, Phys Rev
    40:207). Returns (y, C, birge_ratio)."""
    ys = [np.asarray(y, float) for y, _ in estimates]
    if len(ys) == 1:           # one record: its estimate (a pseudo-inverse round trip of an
        return ys[0], np.asarray(estimates[0][1], float), 1.0   # ill-conditioned C zeroed y)
    # on the records' own scale (D the typical σ): a parameter at a bound has a σ 10¹⁵ times
    # the others', which a pseudo-inverse's cut-off would otherwise take for a null direction
    d = np.sqrt(np.mean([np.diag(np.asarray(c, float)) for _, c in estimates], axis=0))
    d = np.where(d > 0, d, 1.0)
    Ps = [np.linalg.pinv(np.asarray(c, float) / np.outer(d, d)) for _, c in estimates]
    P = sum(Ps)
    Cs = np.linalg.pinv(P)
    y = d * (Cs @ sum(p @ (yi / d) for p, yi in zip(Ps, ys)))
    C = Cs * np.outer(d, d)
    k = len(y)
    dof = k * (len(ys) - 1)
    ratio = 1.0
    if dof > 0:
        chi2 = sum(float((yi - y) / d @ p @ ((yi - y) / d)) for p, yi in zip(Ps, ys))
        ratio = max(1.0, chi2 / dof)
    return y, C * ratio, ratio


def fit_population(Y, C, names, covariates: dict | None = None, level: float = LEVEL,
                   n_boot: int = 200, seed: int = 0, logs=None) -> Population:
    """Stage 2 (module docstring) of N subjects' model-scale estimates ``Y`` (N×k) with
    covariances ``C`` (N×k×k); ``covariates`` name -> N values (ln stature ratio, ...),
    each tried per parameter and kept only if it lowers the LOSO error; ``logs`` per name:
    ln scale (default) or the value (signed parameters)."""
    Y, C = np.asarray(Y, float), np.asarray(C, float)
    n, k = Y.shape
    if n < 2:
        raise ValueError("a population needs at least two subjects")
    covariates = {c: np.asarray(v, float) for c, v in (covariates or {}).items()}
    centre = {c: float(v.mean()) for c, v in covariates.items()}
    margs, chosen, loso = {}, {}, {}
    for j, name in enumerate(names):
        s2 = C[:, j, j]
        cands = {c: v - centre[c] for c, v in covariates.items()}
        best, errs = select_covariates(Y[:, j], s2, cands) if n >= 3 else (None, {})
        chosen[name], loso[name] = best, errs
        margs[name] = marginal(Y[:, j], s2, None if best is None else cands[best], level)
    mu, omega = gts_em(Y, C)
    R = correlation_of(omega)
    Rci = bootstrap_correlation(mu, omega, C, n_boot, seed, level) if k > 1 and n_boot else \
        np.stack([R, R], axis=-1)
    sds = np.array([margs[nm].sd for nm in names])
    for j in range(k):                   # no spread: no correlation to speak of
        if sds[j] == 0.0:
            R[j, :] = R[:, j] = np.nan
            Rci[j, :] = Rci[:, j] = np.nan
            R[j, j] = 1.0
    logs = tuple(bool(v) for v in (np.ones(k, bool) if logs is None else logs))
    return Population(tuple(names), margs, chosen, centre, R, Rci, loso, logs)
