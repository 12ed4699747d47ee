"""The library's frontal-flexion effects (effects/chin_chest.py, flexion_hysteresis.py,
extensor_reflex.py): their laws against closed forms (a static balance of the contact moment
with the head's and neck's inertial moments, written here by hand; the energy one hysteresis
cycle dissipates; nothing from the reflex before its delay), the moment on φ = θ1 + θ2
entering both pitch coordinates, the compiled kernel equal to the Python path with all
engaged, and an effect that exerts nothing changing no bit."""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from atb_neck_ros.model import ModelSpec, build, kernel, simulate
from atb_neck_ros.model.effects import REGISTRY, chin_chest, extensor_reflex, flexion_hysteresis
from atb_neck_ros.model.equilibrium import static_equilibrium
from atb_neck_ros.model.segments import G, L7
from test.conftest import haversine_drive
from test.model.test_kernel import _compiled, _general

# linear pitch springs only (no ATB stop: S2 = S3 = 0), so the hand-written balance below is
# the whole law; V's do not act at rest
SPRING = dict(S2=0.0, S3=0.0, S4=1.0, S5=1.5, V1=1.0, V2=0.0, V3=0.1, theta0=0.0)
K_NECK, K_HEAD = 20.0, 2.0                   # N·m/rad: soft, so the chin reaches the chest


def _pitches(k_neck=K_NECK, k_head=K_HEAD):
    return {"neck_pitch": dict(SPRING, S1=k_neck), "head_pitch": dict(SPRING, S1=k_head)}


def _rot(phi, r):
    x, z = r
    return x * math.cos(phi) + z * math.sin(phi), -x * math.sin(phi) + z * math.cos(phi)


def _balance(q, F, moment):
    """Static balance (N·m) of θ1, θ2 under a forward apparent gravity m·F on every body
    (torso specific force (−F, 0)), by hand: the moment of m·F·x̂ at a point r about a pivot
    is r_z·m·F (positive = flexion); the flexion moment ``moment(φ)`` acts on both."""
    th1, th2 = q
    phi = th1 + th2
    s = L7
    uz = _rot(th1, s.c7t1_to_neck_cg)[1]
    wz = _rot(th1, s.c7t1_to_oc)[1]
    vz = _rot(phi, s.oc_to_head_cg)[1]
    m = moment(phi)
    return (s.neck_mass * F * uz + s.head_mass * F * (wz + vz) - K_NECK * th1 + m,
            s.head_mass * F * vz - K_HEAD * th2 + m)


def test_chin_chest_balances_the_inertial_moments_at_rest():
    """Under a steady 3 G forward load the soft neck flexes until the chest holds the chin:
    the equilibrium the model solves is the hand-written balance's root, the contact carries
    the head (without it φ would be far beyond the contact angle), and it acts on both
    pitch coordinates (with it on θ2 alone the neck balance fails)."""
    F = 3.0 * G
    p = {"phi_c": 0.6, "K_c": 60.0, "C_c": 5.0}
    spec = ModelSpec({**_pitches(), "chin_chest": p})
    th1, th2 = static_equilibrium(build(spec), 0.0, -F, 0.0)
    contact = lambda phi: chin_chest.law(phi, 0.0, **p)                 # noqa: E731
    want = fsolve(lambda q: _balance(q, F, contact), [0.3, 0.4], xtol=1e-13)
    assert np.allclose([th1, th2], want, atol=1e-8)
    assert max(abs(v) for v in _balance((th1, th2), F, contact)) < 1e-8
    phi = th1 + th2
    assert 0.6 + 0.02 < phi < 0.6 + 0.5 and contact(phi) < -1.0       # N·m: carrying
    free = fsolve(lambda q: _balance(q, F, lambda phi: 0.0), [0.3, 0.4], xtol=1e-13)
    assert free.sum() > phi + 0.3
    # the same moment on θ2 only would leave the neck unbalanced by |M|
    neck_only = _balance((th1, th2), F, contact)[0] - contact(phi)
    assert abs(neck_only) > 1.0


def test_chin_chest_only_pushes():
    """Unilateral: nothing before contact, nothing pulling the chin off the chest."""
    law = chin_chest.law
    assert law(0.59, 5.0, 0.6, 500.0, 5.0) == 0.0
    assert law(0.61, 0.0, 0.6, 500.0, 5.0) == pytest.approx(-5.0)
    assert law(0.61, -10.0, 0.6, 500.0, 5.0) == 0.0          # 5 − 50 < 0: separating fast
    assert law(0.61, 10.0, 0.6, 500.0, 5.0) == pytest.approx(-55.0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("r_u", [0.0, 0.3, 1.0])
def test_flexion_hysteresis_dissipates_its_closed_form_per_cycle(sign, r_u):
    """φ = A·sin t over t ∈ [0, π] (load to A, unload to 0): ∮M dφ = −(1 − r_u)·K_h·
    (A − φ_h)³/3, in flexion and extension alike; r_u = 1 is elastic."""
    A, phi_h, K_h = 1.3, 0.8, 700.0
    t = np.linspace(0.0, math.pi, 400_001)
    phi, rate = sign * A * np.sin(t), sign * A * np.cos(t)
    m = np.array([flexion_hysteresis.law(a, b, phi_h, K_h, r_u) for a, b in zip(phi, rate)])
    work = np.trapezoid(m * rate, t)
    want = -(1.0 - r_u) * K_h * (A - phi_h) ** 3 / 3.0
    assert work == pytest.approx(want, abs=1e-6 * K_h * (A - phi_h) ** 3)
    # loading: the ATB stop's S2·e² (thesis eq 4-3) on φ, against the rotation
    assert flexion_hysteresis.law(sign * 1.0, sign, phi_h, K_h, r_u) == \
        pytest.approx(-sign * K_h * 0.2 ** 2)


FLEXION_VALUES = {"chin_chest": {"phi_c": 0.7, "K_c": 400.0, "C_c": 4.0},
                  "flexion_hysteresis": {"phi_h": 0.4, "K_h": 300.0, "r_u": 0.3},
                  "extensor_reflex": {"t_delay": 0.03, "tau": 0.01, "K_e": 20.0, "C_e": 1.0}}


def _flexing(extra):
    return build(ModelSpec({**_pitches(20.0, 5.0), **extra}))


@pytest.mark.skipif(kernel._kernel() is None, reason="numba not installed")
def test_compiled_equals_python_with_contact_and_hysteresis_engaged():
    t, f = haversine_drive(seated_until=0.05, x_frac=-1.0, t_end=0.35)
    model = _flexing(FLEXION_VALUES)
    assert kernel.supports(model)
    # from the same initial state (simulate's compiled Newton root differs from the Python
    # path's hybr root within hybr's tolerance: test_kernel)
    got, _ = _compiled(model, t, f)
    want, _ = _general(model, t, f)
    phi = got[:, 4] + got[:, 7]
    assert phi.max() > 0.7 + 0.05                    # the chin reached the chest
    scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
    assert np.all(np.abs(got - want) <= 1e-12 * scale)
    # and each effect changed the motion (neither is inert)
    for name in FLEXION_VALUES:
        other = {k: v for k, v in FLEXION_VALUES.items() if k != name}
        assert np.abs(simulate(_flexing(other), t, f).data[:, 7] - got[:, 7]).max() > 1e-3


@pytest.mark.parametrize("stepping", ["compiled", "python"])
def test_an_effect_exerting_nothing_changes_no_bit(stepping):
    """K = C = 0: the same rows, bit for bit, as the model without the effects."""
    t, f = haversine_drive(seated_until=0.05, x_frac=-1.0, t_end=0.3)
    zero = {"chin_chest": dict(FLEXION_VALUES["chin_chest"], K_c=0.0, C_c=0.0),
            "flexion_hysteresis": dict(FLEXION_VALUES["flexion_hysteresis"], K_h=0.0),
            "extensor_reflex": dict(FLEXION_VALUES["extensor_reflex"], K_e=0.0, C_e=0.0)}
    want = simulate(_flexing({}), t, f, stepping=stepping).data
    got = simulate(_flexing(zero), t, f, stepping=stepping).data
    assert np.array_equal(got, want)


@pytest.mark.parametrize("stepping", ["compiled", "python"])
def test_the_reflex_acts_only_after_its_delay(stepping):
    """Before t_on + t_delay the extensors are silent: the rows equal the model without them
    bit for bit; after, the activation 1 − exp(−(t − t_on − t_delay)/τ) of active_muscle is
    what the simulator reports for it, and the motion differs."""
    t, f = haversine_drive(seated_until=0.05, x_frac=-1.0, t_end=0.3)
    p = FLEXION_VALUES["extensor_reflex"]
    with_it = simulate(_flexing({"extensor_reflex": p}), t, f, stepping=stepping)
    without = simulate(_flexing({}), t, f, stepping=stepping)
    t_on = with_it.t_on
    assert t_on == without.t_on and 0.05 < t_on < 0.15
    silent = t <= t_on + p["t_delay"]
    assert np.array_equal(with_it.data[silent], without.data[silent])
    late = t > t_on + p["t_delay"] + 0.02
    assert np.abs(with_it.theta2[late] - without.theta2[late]).max() > 1e-3
    # its law at full activation: a stiffness and a damping on φ, against the flexion
    assert extensor_reflex.law(0.5, 2.0, 1.0, 20.0, 1.0) == pytest.approx(-12.0)
    assert extensor_reflex.law(0.5, 2.0, 0.0, 20.0, 1.0) == 0.0


FLEXION_EFFECTS = {"chin_chest", "flexion_hysteresis", "extensor_reflex"}


def test_the_flexion_effects_are_ladder_candidates_once_both_pitch_joints_are_in():
    from atb_neck_ros.analysis.identification.diagnosis import candidates_for
    slip = ModelSpec({"slip_joint": REGISTRY["slip_joint"].typical()})
    assert not FLEXION_EFFECTS & set(candidates_for(slip))
    both = ModelSpec({**_pitches()})
    assert FLEXION_EFFECTS <= set(candidates_for(both))
