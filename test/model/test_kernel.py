"""The compiled kernel (model/kernel.py) compiles the Python path's own functions (the chain's
equations, the effects' laws): the two agree to 1e-12 over every combination of library
effects (what numba's compilation and cache must keep), and the Python path takes over for
anything the kernel does not know."""

import itertools
from dataclasses import replace

import numpy as np
import pytest

from atb_neck_ros.model import FIELD, ModelSpec, Simulator, build, kernel, simulate
from atb_neck_ros.model.chain import chain
from atb_neck_ros.model.effects import REGISTRY
from test.conftest import haversine_drive
from test.model.test_plugins import GOOD as BITE_BAR     # a bite bar on the slip

pytestmark = pytest.mark.skipif(kernel._kernel() is None, reason="numba not installed")

# library values that move every coordinate; the pitch stops engage in the stop cases below
VALUES = {
    "slip_joint": {"k1": 8756.34, "c1": 262.690},
    "slip_hardening": {"k2": 689476.0},
    "slip_quadratic_damping": {"c2": 500.0},
    # (with every parameter the library has, e.g. a neutral angle θ0, at its typical value)
    "neck_pitch": {**REGISTRY["neck_pitch"].typical(),
                   **dict(S1=300.0, S2=1854.54, S3=100.0, S4=0.7, S5=0.05, V1=1.0, V2=0.5,
                          V3=0.1)},
    "head_pitch": {**REGISTRY["head_pitch"].typical(),
                   **dict(S1=40.0, S2=1854.54, S3=50.0, S4=0.7, S5=0.06, V1=2.0, V2=0.5,
                          V3=0.1)},
    "active_muscle": {"t_delay": 0.02, "tau": 0.02, "K_m": 2e4, "C_m": 300.0},
    "seat_coupling": {"omega": 60.0, "zeta": 0.3},
    "helmet_mass": {"dm": 1.2, "dx": 0.03, "dz": 0.02},
    # the hysteresis engages in the drive below (φ = θ1 + θ2 up to ≈ 0.2 rad), not at rest
    # (φ ≈ 0.05 rad: there its loading/unloading switch at φ̇ = 0 would turn on the last
    # bit of the initial state); the contact, at its smallest angle, does not engage
    # (engaged: test_flexion_effects)
    "chin_chest": {"phi_c": 0.6, "K_c": 500.0, "C_c": 5.0},
    "flexion_hysteresis": {"phi_h": 0.1, "K_h": 800.0, "r_u": 0.3},
    "extensor_reflex": {"t_delay": 0.02, "tau": 0.01, "K_e": 50.0, "C_e": 2.0},
}


def _combinations():
    names = list(REGISTRY)
    for k in range(len(names) + 1):
        for combo in itertools.combinations(names, k):
            if all(r in combo for n in combo for r in REGISTRY[n].requires):
                yield combo


COMBOS = list(_combinations())


def _general(model, t, f):
    sim = Simulator(model, stepping="general")
    return np.array([sim.step(tk, *fk) for tk, fk in zip(t.tolist(), f.tolist())]), sim.t_on


def _compiled(model, t, f):
    """The compiled kernel from the general path's initial state (simulate() solves that
    state with the compiled Newton solve, equal to it within hybr's tolerance: tested below)."""
    sim = Simulator(model, stepping="python")
    fx, fy, fz = f[0]
    t_on = t[0] if np.linalg.norm(f[0]) > model.spec.onset_threshold else None
    out, t_on = kernel.run(model, t, f, kernel_state(model, sim._equilibrium(t[0], fx, fz)),
                           t_on)
    return out, t_on


def kernel_state(model, x):
    """The Python step's state (q, q̇, filter states, β) in the kernel's layout."""
    return tuple(x[:6]) + (tuple(x[6:-1]) if model.drive_filter else (0.0, 0.0)) + (x[-1],)


def test_every_library_combination_is_covered():
    # 144 without the three flexion effects; any subset of them joins each of the 36
    # combinations with both pitch joints: 144 + (2³ − 1)·36
    assert len(COMBOS) == 396
    assert set(kernel.KNOWN) == set(REGISTRY)


@pytest.mark.parametrize("chunk", range(4))
def test_kernel_equals_general_kernel_for_every_effect_combination(chunk):
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.25)
    f[:, 1] = 0.05 * f[:, 2]               # out of plane: onset uses all three axes
    for combo in COMBOS[chunk::4]:
        model = build(ModelSpec({n: VALUES[n] for n in combo}))
        assert kernel.supports(model), combo
        got, got_t_on = _compiled(model, t, f)
        want, t_on = _general(model, t, f)
        assert got_t_on == t_on, combo
        scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
        assert np.all(np.abs(got - want) <= 1e-12 * scale), combo
        # simulate() as a whole: the compiled equilibrium is within hybr's tolerance
        whole = simulate(model, t, f)
        assert np.all(np.abs(whole.data - want) <= 1e-6 * scale), combo


@pytest.mark.parametrize("f0", [(0.0, 9.80665), (3.0, 9.80665), (0.0, 0.0), (20.0, 30.0)])
def test_compiled_equilibrium_is_the_static_root(f0):
    """Newton's root is a root of the general path's residual (tighter than hybr's
    acceptance) and the same posture hybr finds, for every combination."""
    for combo in COMBOS:
        model = build(ModelSpec({n: VALUES[n] for n in combo}))
        q = kernel.equilibrium(model, 0.0, *f0)
        assert q is not None, combo
        sim = Simulator(model, stepping="python")
        x = sim._equilibrium(0.0, *f0)
        assert np.allclose(q, x[:3], rtol=1e-7, atol=1e-12), combo
        fT = sim._torso(x, *f0)
        g = chain(sim._P, q[1], q[2], 0.0, 0.0, *fT)[9:12]
        Q = sim._joint(*q, 0.0, 0.0, 0.0, 0.0, None)
        assert max([abs(g[i] + Q[i]) for i in model.free], default=0.0) < 1e-9 * (1 + sum(f0))


def test_zero_joint_stiffness_leaves_the_equilibrium_to_the_relaxation():
    """Thesis model i (S1 = 0): upright is unstable; the Newton solve declines it."""
    gebod = dict(VALUES["neck_pitch"], S1=0.0, S5=0.436332, S3=0.0)
    model = build(ModelSpec({"neck_pitch": gebod, "head_pitch": dict(gebod)}))
    assert kernel.equilibrium(model, 0.0, 1.0, 9.80665) is None
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.1)
    want, _ = _general(model, t, f)
    assert np.allclose(simulate(model, t, f).data, want, rtol=1e-9, atol=1e-9)


def test_kernel_equals_general_beyond_the_pitch_stops_and_unequal_steps():
    """Large rotations (stop, unloading factor, Coulomb) and a jittered sample clock."""
    eff = {"neck_pitch": dict(VALUES["neck_pitch"], S1=0.0, S5=0.3),
           "head_pitch": dict(VALUES["head_pitch"], S1=0.0, S5=0.3),
           "seat_coupling": VALUES["seat_coupling"]}
    for p in (eff["neck_pitch"], eff["head_pitch"]):
        if "theta0" in p:                       # a neutral angle, where the law has one
            p["theta0"] = 0.05
    t, f = haversine_drive(seated_until=0.05, x_frac=1.0, t_end=0.3)
    t = t + np.random.default_rng(1).uniform(0, 4e-4, len(t))      # 1-2 substeps per sample
    model = build(ModelSpec(eff, max_step=8e-4))
    got, _ = _compiled(model, t, f)
    want, _ = _general(model, t, f)
    assert np.abs(want[:, 4]).max() > 0.3               # θ1 beyond the stop
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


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
        simulate(model, t, f, stepping="python")


@pytest.mark.parametrize("chunk", range(2))
def test_compiled_streaming_step_equals_the_batch_kernel_for_every_combination(chunk):
    """The node's compiled step (kernel.Stepper via Simulator(stepping="compiled")) is the batch
    kernel sample by sample (the same step_kernel), so equal to the general kernel to 1e-12
    by the test above; its onset and reset behave as the Python step's."""
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.25)
    f[:, 1] = 0.05 * f[:, 2]
    for combo in COMBOS[chunk::2]:
        model = build(ModelSpec({n: VALUES[n] for n in combo}))
        sim = Simulator(model, stepping="compiled")
        assert sim._stepper is not None, combo
        for _ in range(2):                               # a reset starts the same pass again
            got = np.array([sim.step(tk, *fk) for tk, fk in zip(t.tolist(), f.tolist())])
            want = simulate(model, t, f)
            assert sim.t_on == want.t_on, combo
            scale = np.maximum(np.abs(want.data).max(axis=0), 1e-300)
            assert np.all(np.abs(got - want.data) <= 1e-12 * scale), combo
            sim.reset()


def test_compiled_streaming_step_refuses_stamps_like_the_python_step():
    model = build(ModelSpec({"slip_joint": VALUES["slip_joint"]}))
    for sim in (Simulator(model, stepping="compiled"), Simulator(model, stepping="python")):
        sim.step(0.0, 0.0, 0.0, 9.80665)
        sim.step(0.001, 0.0, 0.0, 9.80665)
        with pytest.raises(ValueError, match="must increase"):
            sim.step(0.001, 0.0, 0.0, 9.80665)


@pytest.fixture
def bite_bar(tmp_path):
    """A plugin effect loaded from a file, as ``--plugin`` loads one; unregistered after."""
    from atb_neck_ros.model.effects import plugins
    (tmp_path / "bite_bar.py").write_text(BITE_BAR.format(name="kernel_test_bite_bar"))
    name = plugins.load(str(tmp_path / "bite_bar.py"))
    yield name
    REGISTRY.pop(name)
    plugins.SOURCES.pop(name, None)


def test_plugin_model_steps_in_python_even_when_compiled_is_asked(bite_bar):
    """A model with a plugin effect: the compiled stepping is asked for, the kernel does not
    know the plugin, so the plugin's own law is integrated, in Python (the same rows as the
    Python step), and it acts (the bite bar holds the slip near its gap)."""
    spec = ModelSpec({"slip_joint": VALUES["slip_joint"],
                      bite_bar: {"k_bite": 1e5, "gap": 0.002}})
    model = build(spec)
    assert not kernel.supports(model)
    t, f = haversine_drive(seated_until=0.05, t_end=0.2)
    rows = {s: np.array([sim.step(tk, *fk) for tk, fk in zip(t.tolist(), f.tolist())])
            for s, sim in ((s, Simulator(model, stepping=s)) for s in ("compiled", "python"))}
    assert np.array_equal(rows["compiled"], rows["python"])
    assert np.array_equal(simulate(model, t, f).data, rows["python"])
    library = simulate(build(ModelSpec({"slip_joint": VALUES["slip_joint"]})), t, f)
    slip = rows["python"][:, FIELD["slip"]]
    assert slip.max() < 0.5 * library.slip.max()          # the plugin's law, not the library's


def test_an_unknown_stepping_is_refused():
    model = build(ModelSpec({"slip_joint": VALUES["slip_joint"]}))
    t, f = haversine_drive(t_end=0.01)
    with pytest.raises(ValueError, match="stepping 'fast'"):
        Simulator(model, stepping="fast")
    with pytest.raises(ValueError, match="stepping 'fast'"):
        simulate(model, t, f, stepping="fast")


def test_compiled_streaming_step_equals_the_python_streaming_step():
    """Sample by sample against the Python step itself (not the batch kernel), with uneven
    sample spacing (0.5–3 ms: several RK4 substeps), an out-of-plane drive, an x burst and a
    reset part-way (a new pass re-initialises at equilibrium)."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5e-3, 3e-3, 300))
    t -= t[0]
    f = np.zeros((300, 3))
    f[:, 2] = 9.80665 + 80.0 * np.exp(-((t - 0.15) / 0.02) ** 2)
    f[:, 1] = 0.05 * f[:, 2]
    f[:, 0] = 30.0 * np.exp(-((t - 0.2) / 0.01) ** 2)
    for combo in COMBOS[::3]:
        model = build(ModelSpec({n: VALUES[n] for n in combo}))
        fast, ref = Simulator(model, "compiled"), Simulator(model, "general")
        got, want = [], []
        for k, (tk, fk) in enumerate(zip(t.tolist(), f.tolist())):
            if k == 200:
                fast.reset()
                ref.reset()
            got.append(fast.step(tk, *fk))
            want.append(ref.step(tk, *fk))
            assert fast.t_on == ref.t_on, (combo, k)
        got, want = np.array(got), np.array(want)
        scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
        assert np.all(np.abs(got - want) <= 1e-12 * scale), combo
