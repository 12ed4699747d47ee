"""The population model's statistics (analysis/cohort/population.py) on cohorts drawn from KNOWN
population distributions by this test's own generator: θ_i ~ N(μ, Ω) on the ln scale, the
estimates y_i ~ N(θ_i, C_i) with C_i of the size the cohort's fits give (σ of ln k1, k2, c1
between 1 % and 15 %, correlated). Coverage is checked at the stated 95 % against the binomial
bound (the 0.1 % quantile of Binomial(R, 0.95): a correct method fails this test once in a
thousand runs; the seeds are fixed, so the test is deterministic)."""

import numpy as np
import pytest
from scipy import stats

from atb_neck_ros.analysis.cohort import population as pop

NAMES = ("k1", "k2", "c1")
MU = np.log([8756.34, 689476.0, 262.69])
SD = np.array([0.20, 0.30, 0.20])
R_TRUE = np.array([[1.0, 0.5, 0.0], [0.5, 1.0, -0.3], [0.0, -0.3, 1.0]])
OMEGA = np.outer(SD, SD) * R_TRUE
N_SUBJECTS = 9
REPS = 400


def stage1_cov(rng, n):
    """Realistic per-subject estimation covariances: σ 1-15 % of the value, correlation
    −0.8 between k1 and k2 (they trade off in a fit), others ±0.3."""
    out = []
    for _ in range(n):
        s = rng.uniform(0.01, 0.15, size=3)
        r = np.array([[1.0, -0.8, 0.2], [-0.8, 1.0, -0.3], [0.2, -0.3, 1.0]])
        out.append(np.outer(s, s) * r)
    return np.array(out)


def cohort(rng, omega=OMEGA, n=N_SUBJECTS):
    C = stage1_cov(rng, n)
    theta = rng.multivariate_normal(MU, omega, size=n)
    Y = np.array([rng.multivariate_normal(t, c) for t, c in zip(theta, C)])
    return Y, C


def floor(reps, level=0.95):
    return stats.binom.ppf(0.001, reps, level)


def test_means_and_sds_cover_the_truth_at_their_stated_rate():
    rng = np.random.default_rng(2201)
    cover_mean = np.zeros(3, int)
    cover_sd = np.zeros(3, int)
    for _ in range(REPS):
        Y, C = cohort(rng)
        for j in range(3):
            m = pop.marginal(Y[:, j], C[:, j, j])
            cover_mean[j] += m.b_ci[0, 0] <= MU[j] <= m.b_ci[0, 1]
            cover_sd[j] += m.sd_ci[0] <= SD[j] <= m.sd_ci[1]
    lo = floor(REPS)
    assert np.all(cover_mean >= lo), (cover_mean, lo)
    assert np.all(cover_sd >= lo), (cover_sd, lo)
    # and not trivially: the Q-profile interval is exact, so it is not far above 95 % either
    assert np.all(cover_sd <= stats.binom.ppf(0.999, REPS, 0.95)), cover_sd


def test_estimation_error_is_not_counted_as_spread():
    """The naive SD of the estimates is inflated by the estimation error; the two-stage SD
    is not (its mean over replications is close to the truth, the naive one is not)."""
    rng = np.random.default_rng(2202)
    big_c = []
    two_stage, naive = [], []
    for _ in range(200):
        C = stage1_cov(rng, N_SUBJECTS) * 4.0           # σ 2-30 %: comparable to the spread
        theta = rng.multivariate_normal(MU, OMEGA, size=N_SUBJECTS)
        Y = np.array([rng.multivariate_normal(t, c) for t, c in zip(theta, C)])
        two_stage.append(pop.marginal(Y[:, 0], C[:, 0, 0]).sd ** 2)
        naive.append(np.var(Y[:, 0], ddof=1))
        big_c.append(C[:, 0, 0].mean())
    assert np.mean(naive) - SD[0] ** 2 == pytest.approx(np.mean(big_c), rel=0.3)
    assert np.mean(two_stage) == pytest.approx(SD[0] ** 2, rel=0.25)


def test_zero_spread_is_not_given_one():
    """Every subject the same: the SD is 0 in most cohorts, its interval includes 0 in at
    least the binomial bound of them, and it is never a spurious spread of the size a
    population has (the median upper end stays below the realistic 20 %)."""
    rng = np.random.default_rng(2203)
    zero, incl0, upper = 0, 0, []
    for _ in range(REPS):
        Y, C = cohort(rng, omega=np.zeros((3, 3)))
        m = pop.marginal(Y[:, 0], C[:, 0, 0])
        zero += m.sd == 0.0
        incl0 += m.sd_ci[0] == 0.0
        upper.append(m.sd_ci[1])
    assert incl0 >= floor(REPS)
    assert zero >= 0.5 * REPS          # Q(0) ~ χ²(8) < 8 in about 57 % of cohorts
    assert np.median(upper) < SD[0]


def test_gts_correlation_recovers_the_truth_on_large_cohorts():
    """GTS EM is consistent: with 400 subjects its Ω is the truth to within sampling error."""
    rng = np.random.default_rng(2204)
    Y, C = cohort(rng, n=400)
    mu, omega = pop.gts_em(Y, C)
    np.testing.assert_allclose(mu, MU, atol=0.05)
    np.testing.assert_allclose(pop.correlation_of(omega), R_TRUE, atol=0.15)
    np.testing.assert_allclose(np.sqrt(np.diag(omega)), SD, rtol=0.15)


def test_gts_with_no_spread_converges_to_zero_omega():
    rng = np.random.default_rng(2205)
    Y, C = cohort(rng, omega=np.zeros((3, 3)), n=50)
    _, omega = pop.gts_em(Y, C, iters=2000)
    assert np.all(np.sqrt(np.diag(omega)) < 0.03)


def test_a_covariate_is_kept_only_when_it_predicts():
    rng = np.random.default_rng(2206)
    n = 9
    x = np.linspace(-0.1, 0.1, n)              # ln body-mass ratio, ±10 %
    s2 = np.full(n, 0.02 ** 2)
    y_dep = MU[0] + 2.0 * x + rng.normal(0, 0.03, n) + rng.normal(0, 0.02, n)
    y_ind = MU[0] + rng.normal(0, 0.2, n) + rng.normal(0, 0.02, n)
    kept, errs = pop.select_covariates(y_dep, s2, {"mass": x})
    assert kept == "mass" and errs["mass"] < errs["none"]
    noise = rng.permutation(x)
    kept, errs = pop.select_covariates(y_ind, s2, {"mass": noise})
    assert (kept is None) == (errs["none"] <= errs["mass"])


def test_combine_records_inflates_for_disagreement():
    c = np.diag([0.01, 0.01]) ** 2
    y, C, ratio = pop.combine([(np.array([0.0, 0.0]), c), (np.array([0.0, 0.0]), c)])
    assert ratio == 1.0 and np.allclose(C, c / 2)
    y, C, ratio = pop.combine([(np.array([0.1, 0.0]), c), (np.array([-0.1, 0.0]), c)])
    assert ratio > 1.0 and C[0, 0] > c[0, 0] / 2
    assert np.allclose(y, 0.0)


def test_fit_population_with_too_few_subjects_refuses():
    with pytest.raises(ValueError):
        pop.fit_population(np.zeros((1, 3)), np.zeros((1, 3, 3)) + np.eye(3), NAMES)


def test_combine_keeps_a_record_with_a_parameter_at_its_bound():
    """A fit with one parameter on its zero bound: σ of its ln 10¹² times the others'. One
    record is its own estimate (a pseudo-inverse round trip returned y = 0: the subject's
    stiffness became 1 N/m), and two such records give the precision-weighted mean of each
    parameter (diagonal C: per parameter, Σ y/σ² / Σ 1/σ²)."""
    from atb_neck_ros.analysis.cohort.population import combine
    y1, c1 = np.array([3.4, 9.6, -34.5]), np.diag([1e-3, 1e-4, 1e24])
    y, C, ratio = combine([(y1, c1)])
    assert np.array_equal(y, y1) and np.array_equal(C, c1) and ratio == 1.0
    y2, c2 = np.array([3.6, 9.7, -30.0]), np.diag([4e-3, 1e-4, 1e20])
    y, C, _ = combine([(y1, c1), (y2, c2)])
    w1, w2 = 1 / np.diag(c1), 1 / np.diag(c2)
    assert np.allclose(y[:2], ((y1 * w1 + y2 * w2) / (w1 + w2))[:2], rtol=1e-9)
