"""A signed parameter (a neutral angle θ0, negative for some people) in the population model:
modelled as it is, not on ln — it used to be refused ("the ln scale needs a positive value")."""

from types import SimpleNamespace

import numpy as np
from scipy import stats

from atb_neck_ros import config
from atb_neck_ros.analysis.cohort import population as pop
from atb_neck_ros.analysis.cohort import population_study as study
from atb_neck_ros.cli import population as cli

KEYS = ["effects.neck_pitch.S1", "effects.neck_pitch.theta0"]
UNITS = {KEYS[0]: "N·m/rad", KEYS[1]: "rad"}


def test_scales_follow_the_parameters_range():
    cfg = config.load("config/nbdl_typical.yaml")
    assert study.log_scales(cfg, KEYS) == (True, False)


def test_to_scale_maps_only_the_ln_entries():
    v, cov = np.array([20.0, -0.1]), np.array([[4.0, 0.02], [0.02, 0.0025]])
    y, c = pop.to_scale(v, cov, [True, False])
    assert np.allclose(y, [np.log(20.0), -0.1])
    # delta method J = diag(1/20, 1): C_y = J C J
    assert np.allclose(c, [[4.0 / 400, 0.02 / 20], [0.02 / 20, 0.0025]])
    assert np.allclose(pop.from_scale(y, [True, False]), v)


def _fit(name, subject, s1, th0):
    return {"status": "ok", "name": name, "subject": subject, "result": {
        "covariance": [[1.0, 0.0], [0.0, 1e-4]],
        "parameters": {KEYS[0]: {"value": s1, "on_bound": False},
                       KEYS[1]: {"value": th0, "on_bound": False}}}}


def test_a_negative_neutral_angle_enters_the_population():
    sf = SimpleNamespace(subjects={f"V{i}": None for i in range(5)})
    th0 = [-0.15, -0.05, 0.02, -0.11, 0.08]
    fits = [_fit(f"r{i}", f"V{i}", 20.0 + 5 * i, t) for i, t in enumerate(th0)]
    logs = (True, False)
    ids, Y, C, _, skipped = study.stage1(sf, fits, KEYS, logs)
    assert not skipped and ids == list(sf.subjects)
    assert np.allclose(Y[:, 1], th0)
    P = pop.fit_population(Y, C, KEYS, n_boot=0, logs=logs)
    doc = study.population_doc(P, ids, Y, C, KEYS, UNITS, {})
    p = doc["parameters"][KEYS[1]]
    assert p["scale"] == "linear" and p["cv"] is None and p["sd_unit"] == "rad"
    assert p["mean_ci95"][0] < p["mean"] < p["mean_ci95"][1] and p["mean"] < 0
    assert doc["scales"] == ["ln", "linear"]
    assert doc["subjects"]["V0"][KEYS[1]]["value"] == -0.15
    rows = cli.param_rows(doc, KEYS, UNITS)
    assert rows[1][3].endswith(" rad") and rows[1][5] == "—"
    assert "in unit" in cli.param_header(doc, KEYS)[3]


def test_the_signed_mean_interval_covers_the_truth():
    """Seven subjects, θ0 ~ N(−0.1, 0.08²) rad, each estimated with σ 0.03 rad: the 95 %
    interval of the typical value covers −0.1 in at least the binomial 0.1 % quantile of
    200 populations."""
    rng = np.random.default_rng(3)
    covered, n_pop = 0, 200
    for _ in range(n_pop):
        theta = rng.normal(-0.1, 0.08, 7)
        y = theta + rng.normal(0.0, 0.03, 7)
        m = pop.marginal(y, np.full(7, 0.03 ** 2))
        covered += m.b_ci[0][0] <= -0.1 <= m.b_ci[0][1]
    assert covered >= stats.binom.ppf(0.001, n_pop, 0.95), covered


def test_the_envelope_draws_a_signed_parameter_as_it_is():
    from atb_neck_ros.design import population_envelope as penv
    cfg = config.load("config/nbdl_typical.yaml")
    doc = {"names": KEYS, "scales": ["ln", "linear"],
           "scale_mean": [np.log(20.0), -0.1], "scale_covariance": [[0.01, 0.0], [0.0, 1e-4]],
           "parameters": {k: {"covariate": None} for k in KEYS}}
    pm = penv.load_population(doc, cfg.spec)
    drawn = penv.draw_subjects(pm, 200, seed=1)
    th0 = np.array([over["neck_pitch"]["theta0"] for _, over in drawn])
    s1 = np.array([over["neck_pitch"]["S1"] for _, over in drawn])
    assert abs(th0.mean() + 0.1) < 4 * 0.01 / np.sqrt(200) and (th0 < 0).all()
    assert abs(np.log(s1).mean() - np.log(20.0)) < 4 * 0.1 / np.sqrt(200)
