"""The compiled batch kernel (model/kernel.py) is the general Python kernel's equations: equal
to 1e-12 over every combination of library effects, and the Python path takes over for
anything it does not know."""

import itertools
from dataclasses import replace

import numpy as np
import pytest

from atb_neck_ros.model import ModelSpec, Simulator, build, kernel, simulate
from atb_neck_ros.model.effects import REGISTRY
from test.conftest import haversine_drive

pytestmark = pytest.mark.skipif(kernel._kernel() is None, reason="numba not installed")

# library values that move every coordinate; the pitch stops engage in the stop cases below
VALUES = {
    "slip_joint": {"k1": 8756.34, "c1": 262.690},
    "slip_hardening": {"k2": 689476.0},
    "slip_quadratic_damping": {"c2": 500.0},
    "neck_pitch": dict(S1=300.0, S2=1854.54, S3=100.0, S4=0.7, S5=0.05, V1=1.0, V2=0.5,
                       V3=0.1),
    "head_pitch": dict(S1=40.0, S2=1854.54, S3=50.0, S4=0.7, S5=0.06, V1=2.0, V2=0.5, V3=0.1),
    "active_muscle": {"t_delay": 0.02, "tau": 0.02, "K_m": 2e4, "C_m": 300.0},
    "seat_coupling": {"omega": 60.0, "zeta": 0.3},
    "helmet_mass": {"dm": 1.2, "dx": 0.03, "dz": 0.02},
}


def _combinations():
    names = list(REGISTRY)
    for k in range(len(names) + 1):
        for combo in itertools.combinations(names, k):
            if all(r in combo for n in combo for r in REGISTRY[n].requires):
                yield combo


COMBOS = list(_combinations())


def _general(model, t, f):
    sim = Simulator(model, general=True)
    return np.array([sim.step(tk, *fk) for tk, fk in zip(t.tolist(), f.tolist())]), sim.t_on


def test_every_library_combination_is_covered():
    assert len(COMBOS) == 144
    assert set(kernel.KNOWN) == set(REGISTRY)


@pytest.mark.parametrize("chunk", range(4))
def test_kernel_equals_general_kernel_for_every_effect_combination(chunk):
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.25)
    f[:, 1] = 0.05 * f[:, 2]               # out of plane: onset uses all three axes
    for combo in COMBOS[chunk::4]:
        model = build(ModelSpec({n: VALUES[n] for n in combo}))
        assert kernel.supports(model), combo
        got = simulate(model, t, f)
        want, t_on = _general(model, t, f)
        assert got.t_on == t_on, combo
        scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
        assert np.all(np.abs(got.data - want) <= 1e-12 * scale), combo


def test_kernel_equals_general_beyond_the_pitch_stops_and_unequal_steps():
    """Large rotations (stop, unloading factor, Coulomb) and a jittered sample clock."""
    eff = {"neck_pitch": dict(VALUES["neck_pitch"], S1=0.0, S5=0.3),
           "head_pitch": dict(VALUES["head_pitch"], S1=0.0, S5=0.3),
           "seat_coupling": VALUES["seat_coupling"]}
    t, f = haversine_drive(seated_until=0.05, x_frac=1.0, t_end=0.3)
    t = t + np.random.default_rng(1).uniform(0, 4e-4, len(t))      # 1-2 substeps per sample
    model = build(ModelSpec(eff, max_step=8e-4))
    got = simulate(model, t, f)
    want, _ = _general(model, t, f)
    assert np.abs(got.theta1).max() > 0.3               # beyond the stop
    assert np.allclose(got.data, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_plugin_or_changed_effect_falls_back_to_python(monkeypatch):
    """An effect the kernel does not know by identity (a plugin reusing a library name) runs
    the general Python path, so its own law is what gets integrated."""
    import atb_neck_ros.model.effects as effects
    import atb_neck_ros.model.model as model_mod
    stiff = replace(REGISTRY["slip_joint"], force=lambda p: (0, lambda s, v, t, t_on:
                                                             -(4 * p["k1"] * s + p["c1"] * v)))
    reg = dict(REGISTRY, slip_joint=stiff)
    monkeypatch.setattr(effects, "REGISTRY", reg)
    monkeypatch.setattr(model_mod, "REGISTRY", reg)
    model = build(ModelSpec({"slip_joint": VALUES["slip_joint"]}))
    assert not kernel.supports(model)
    t, f = haversine_drive(seated_until=0.05, t_end=0.2)
    got = simulate(model, t, f)
    want, _ = _general(model, t, f)
    assert np.allclose(got.data, want, rtol=1e-12, atol=1e-15)
    monkeypatch.undo()
    library = simulate(build(ModelSpec({"slip_joint": VALUES["slip_joint"]})), t, f)
    assert np.abs(library.slip - got.slip).max() > 1e-3      # the plugin's law, not ours


def test_stamps_that_do_not_increase_raise_like_the_step():
    model = build(ModelSpec({"slip_joint": VALUES["slip_joint"]}))
    t, f = haversine_drive(t_end=0.05)
    t[10] = t[9]
    with pytest.raises(ValueError, match="must increase"):
        simulate(model, t, f)
    with pytest.raises(ValueError, match="must increase"):
        simulate(model, t, f, compiled=False)
