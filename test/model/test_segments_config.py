"""Segments as config keys: every field of model/segments.py is ``segments.<field>``,
validated with one-line errors (file, key, unit, range); both integration paths read the
segment properties from the config; defaults are L7's."""

import array
import textwrap

import numpy as np
import pytest

from atb_neck_ros import config
from atb_neck_ros.errors import UserError
from atb_neck_ros.model import G, ModelSpec, Simulator, build, kernel, simulate
from atb_neck_ros.model import segments as segmod
from atb_neck_ros.model.segments import L7, Segments
from test.model.test_kernel import kernel_state
from test.conftest import haversine_drive

OTHER = Segments(neck_mass=1.3, neck_inertia=0.0025, head_mass=4.6, head_inertia=0.028,
                 c7t1_to_neck_cg=(0.012, 0.050), c7t1_to_oc=(0.030, 0.120),
                 oc_to_head_cg=(0.015, 0.045), oc_to_head_imu=(0.030, 0.040))


def _write(tmp_path, body):
    p = tmp_path / "c.yaml"
    p.write_text("atb_neck:\n  ros__parameters:\n" + textwrap.indent(textwrap.dedent(body), "    "))
    return p


def test_every_segment_field_is_a_config_key_defaulting_to_l7():
    flat = config.to_params(config.Config())
    keys = {k[len("segments."):] for k in flat if k.startswith("segments.")}
    assert keys == set(segmod.FIELDS) == {f for f in Segments.__dataclass_fields__}
    assert config.from_params({}).spec.segments == L7
    assert flat["segments.c7t1_to_oc"] == [0.045212, 0.105918]


def test_non_l7_segments_round_trip_exactly(tmp_path):
    cfg = config.with_segments(config.load("config/l7_slip.yaml"), OTHER)
    config.dump(cfg, tmp_path / "o.yaml")
    assert config.load(tmp_path / "o.yaml").spec.segments == OTHER
    # node parameters arrive as array.array('d') for [x, z]
    flat = {k: (array.array("d", v) if isinstance(v, list) else v)
            for k, v in config.to_params(cfg).items()}
    assert config.from_params(flat).spec.segments == OTHER


@pytest.mark.parametrize("body,words", [
    ("segments: {head_mass: 25.0}\n", ["segments.head_mass", "kg", "[2, 20]"]),
    ("segments: {head_mass: -1.0}\n", ["segments.head_mass", "kg"]),
    ("segments: {head_inertia: 0.3575}\n", []),          # in range: accepted
    ("segments: {neck_inertia: 1.0}\n", ["segments.neck_inertia", "kg·m²"]),
    ("segments: {c7t1_to_oc: [0.045, 4.17]}\n", ["segments.c7t1_to_oc", "z", "m", "0.25"]),
    ("segments: {oc_to_head_cg: [0.02]}\n", ["segments.oc_to_head_cg", "[x, z]", "m"]),
    ("segments: {oc_to_head_cg: 0.02}\n", ["segments.oc_to_head_cg", "[x, z]"]),
    ("segments: {oc_to_head_cg: [0.02, .nan]}\n", ["segments.oc_to_head_cg", "finite"]),
    ("segments: {head_volume: 1.0}\n", ["segments.head_volume", "unknown", "neck_mass"]),
])
def test_bad_segment_values_are_one_line_naming_file_key_unit(tmp_path, body, words):
    path = _write(tmp_path, body)
    if not words:
        assert config.load(path).spec.segments.head_inertia == 0.3575
        return
    with pytest.raises(UserError) as e:
        config.load(path)
    msg = str(e.value)
    assert "\n" not in msg and str(path) in msg
    for w in words:
        assert w in msg, (w, msg)


EFFECTS = {"slip_joint": {"k1": 8756.34, "c1": 262.690}, "slip_hardening": {"k2": 689476.0},
           "head_pitch": {"S1": 40.0, "S2": 1854.54, "S3": 50.0, "S4": 0.7, "S5": 0.06,
                          "V1": 2.0, "V2": 0.5, "V3": 0.1},
           "neck_pitch": {"S1": 300.0, "S2": 1854.54, "S3": 100.0, "S4": 0.7, "S5": 0.05,
                          "V1": 1.0, "V2": 0.5, "V3": 0.1},
           "helmet_mass": {"dm": 1.0, "dx": 0.03, "dz": 0.02}}


@pytest.mark.skipif(kernel._kernel() is None, reason="numba not installed")
def test_compiled_and_python_paths_take_the_segments_from_the_config():
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.25)
    spec = ModelSpec(EFFECTS, segments=OTHER)
    model = build(spec)
    assert kernel.supports(model)
    fast = simulate(model, t, f).data
    slow = simulate(model, t, f, stepping="python").data
    scale = np.maximum(np.abs(slow).max(axis=0), 1e-300)
    assert np.all(np.abs(fast - slow) <= 1e-6 * scale)       # equilibria within hybr's tol
    # from the same initial state the two kernels agree to 1e-12 (test_kernel's standard)
    sim = Simulator(model, stepping="python")
    x = sim._equilibrium(t[0], f[0, 0], f[0, 2])
    out, _ = kernel.run(model, t, f, kernel_state(model, x), None)
    gen = Simulator(model, stepping="general")
    want = np.array([gen.step(tk, *fk) for tk, fk in zip(t.tolist(), f.tolist())])
    assert np.all(np.abs(out - want) <= 1e-12 * scale)
    # and the result differs from L7's: the segments are really used
    l7 = simulate(build(ModelSpec(EFFECTS)), t, f).data
    assert np.abs(l7 - fast).max() > 0.1 * np.abs(l7).max()


@pytest.mark.parametrize("stepping", ["compiled", "python"])
def test_static_compression_under_1g_follows_the_head_mass(stepping):
    """Slip only, at rest under 1 G: k1·s + k2·s² = (m_N + m_H)·g (the neck pitch locked,
    every segment's weight goes through the slip)."""
    k1, k2 = 8756.34, 689476.0
    t = np.arange(0.0, 0.02, 1e-3)
    f = np.c_[np.zeros_like(t), np.zeros_like(t), np.full_like(t, G)]
    for head in (3.0, 5.923916352200001, 9.5):
        seg = Segments(head_mass=head)
        spec = ModelSpec({"slip_joint": {"k1": k1, "c1": 262.69},
                          "slip_hardening": {"k2": k2}}, segments=seg)
        r = simulate(build(spec), t, f, stepping=stepping)
        w = (seg.neck_mass + head) * G
        s = (-k1 + np.sqrt(k1 * k1 + 4 * k2 * w)) / (2 * k2)
        assert r.slip[0] == pytest.approx(s, rel=1e-6)
        assert r.slip[-1] == pytest.approx(s, rel=1e-6)       # and it stays there
        assert -r.neck_fz[-1] == pytest.approx(head * G, rel=1e-6)   # compression = weight
