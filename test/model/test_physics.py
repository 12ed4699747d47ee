"""The model against independent results: closed forms, analytic frequencies, energy."""

import math

import numpy as np
import pytest

from atb_neck_ros.model import G, L7, ModelSpec, Simulator, build, simulate
from atb_neck_ros.model.effects import REGISTRY
from atb_neck_ros.model.effects.pitch_joint import atb_torque
from test.conftest import haversine_drive

M_TOTAL = L7.neck_mass + L7.head_mass
IN = 0.0254


def _crossing_period(t, y):
    """Mean period from linearly interpolated upward zero crossings."""
    idx = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return np.diff(tc).mean()


def test_undamped_linear_slip_frequency():
    k1 = 8756.34
    model = build(ModelSpec({"slip_joint": {"k1": k1, "c1": 0.0}}))
    t = np.arange(0.0, 3.0, 1e-3)
    f = np.zeros((len(t), 3))
    f[:, 2] = 2 * G
    f[0, 2] = G                                    # equilibrium at 1 G, then a 2 G step
    r = simulate(model, t, f)
    s_eq = M_TOTAL * 2 * G / k1
    period = _crossing_period(t[5:], r.slip[5:] - s_eq)
    assert period == pytest.approx(2 * math.pi / math.sqrt(k1 / M_TOTAL), rel=1e-3)


@pytest.mark.parametrize("k2", [0.0, 689476.0])
def test_static_equilibrium_closed_form(k2):
    k1 = 8756.34
    eff = {"slip_joint": {"k1": k1, "c1": 262.69}}
    if k2:
        eff["slip_hardening"] = {"k2": k2}
    sim = Simulator(build(ModelSpec(eff)), stepping="python")
    row = sim.step(0.0, 0.0, 0.0, G)
    w = M_TOTAL * G
    expected = w / k1 if not k2 else (-k1 + math.sqrt(k1 * k1 + 4 * k2 * w)) / (2 * k2)
    assert row[1] == pytest.approx(expected, rel=1e-9)
    # and it stays there: at equilibrium nothing moves
    for k in range(1, 200):
        row = sim.step(k * 1e-3, 0.0, 0.0, G)
    assert row[1] == pytest.approx(expected, rel=1e-9)
    assert row[3] == pytest.approx(w, rel=1e-9)            # slip force carries the weight


def _rot(phi, v):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([v[0] * c + v[1] * s, -v[0] * s + v[1] * c])


def _perp(v):
    return np.array([v[1], -v[0]])


def _energy(r, f, p_slip, p_pitch):
    """Total energy from the outputs with the test's own kinematics (not the model's M)."""
    seg = L7
    E = []
    for k in range(len(r.t)):
        s, sd, th1, w1, th2, w2 = (r.slip[k], r.slip_rate[k], r.theta1[k], r.theta1_rate[k],
                                   r.theta2[k], r.theta2_rate[k])
        phi, wp = th1 + th2, w1 + w2
        u, w, v = (_rot(th1, seg.c7t1_to_neck_cg), _rot(th1, seg.c7t1_to_oc),
                   _rot(phi, seg.oc_to_head_cg))
        p1, dp1 = np.array([0.0, -s]), np.array([0.0, -sd])
        pN, vN = p1 + u, dp1 + w1 * _perp(u)
        pH, vH = p1 + w + v, dp1 + w1 * _perp(w) + wp * _perp(v)
        T = 0.5 * (seg.neck_mass * vN @ vN + seg.head_mass * vH @ vH
                   + seg.neck_inertia * w1 ** 2 + seg.head_inertia * wp ** 2)
        fv = f[k, [0, 2]]
        V = seg.neck_mass * fv @ pN + seg.head_mass * fv @ pH
        V += 0.5 * p_slip["k1"] * s ** 2 + p_slip["k2"] * abs(s) ** 3 / 3
        for th in (th1, th2):
            a, S5 = abs(th), p_pitch["S5"]
            V += 0.5 * p_pitch["S1"] * th ** 2
            if a > S5:
                V += p_pitch["S2"] * (a - S5) ** 3 / 3 + p_pitch["S3"] * (a - S5) ** 4 / 4
        E.append((T, V))
    return np.array(E)


def test_energy_conserved_without_damping():
    p_slip = {"k1": 8756.34, "k2": 689476.0}
    p_pitch = dict(S1=40.0, S2=500.0, S3=300.0, S4=1.0, S5=0.05, V1=0.0, V2=0.0, V3=0.1)
    eff = {"slip_joint": {"k1": p_slip["k1"], "c1": 0.0},
           "slip_hardening": {"k2": p_slip["k2"]},
           "neck_pitch": dict(p_pitch), "head_pitch": dict(p_pitch)}
    model = build(ModelSpec(eff, max_step=1e-4))
    t = np.arange(0.0, 1.0, 1e-3)
    f = np.tile([0.4 * G, 0.0, 3.0 * G], (len(t), 1))
    f[0] = [0.0, 0.0, G]
    r = simulate(model, t, f)
    assert np.degrees(np.abs(r.head_pitch)).max() > 5           # the pitch joints do move
    E = _energy(r, f, p_slip, p_pitch)[1:]                       # constant drive from sample 1
    total = E.sum(axis=1)
    assert (total.max() - total.min()) / E[:, 0].max() < 1e-6


def test_halving_the_step_changes_head_peak_below_0p1_percent():
    eff = {n: e.typical() for n, e in REGISTRY.items()}
    t, f = haversine_drive(seated_until=0.05, x_frac=0.15)
    peaks = [simulate(build(ModelSpec(eff, max_step=h)), t, f).head_fz.max()
             for h in (1e-3, 0.5e-3)]
    assert abs(peaks[0] - peaks[1]) / peaks[1] < 1e-3


def test_small_angle_head_pitch_frequency():
    S1 = 200.0
    eff = {"head_pitch": dict(S1=S1, S2=0.0, S3=0.0, S4=1.0, S5=1.5, V1=0.0, V2=0.0, V3=0.1)}
    model = build(ModelSpec(eff))
    t = np.arange(0.0, 1.5, 1e-3)
    f = np.zeros((len(t), 3))
    f[1:6, 0] = 2 * G                  # a short forward kick, then free fall (no gravity moment)
    r = simulate(model, t, f)
    assert 0.002 < np.abs(r.theta2).max() < 0.05
    i_oc = L7.head_inertia + L7.head_mass * (L7.oc_to_head_cg[0] ** 2 + L7.oc_to_head_cg[1] ** 2)
    period = _crossing_period(t[10:], r.theta2[10:])
    assert period == pytest.approx(2 * math.pi / math.sqrt(S1 / i_oc), rel=1e-3)


def test_torque_law_unloading_factor_and_coulomb():
    k = dict(S1=10.0, S2=100.0, S3=50.0, S4=0.3, S5=0.2, V1=0.0, V2=0.0, V3=0.1)
    th = 0.5
    e = th - 0.2
    loading = atb_torque(th, +1.0, **k)
    unloading = atb_torque(th, -1.0, **k)
    stop = 100 * e ** 2 + 50 * e ** 3
    assert loading == pytest.approx(-(10 * th + stop))
    assert unloading == pytest.approx(-(10 * th + 0.3 * stop))          # eq 4-3, S4 on unloading
    assert atb_torque(-th, -1.0, **k) == pytest.approx(-loading)        # odd symmetry
    assert atb_torque(0.1, -1.0, **k) == pytest.approx(-1.0)            # inside stop: no S4
    c = dict(S1=0.0, S2=0.0, S3=0.0, S4=1.0, S5=1.0, V1=0.0, V2=2.0, V3=0.1)
    assert atb_torque(0.0, 5.0, **c) == pytest.approx(-2.0)             # full Coulomb, eq 4-4
    assert atb_torque(0.0, -0.5, **c) == pytest.approx(2.0)
    assert atb_torque(0.0, 0.05, **c) == pytest.approx(-2.0 * 0.05 / 0.1)   # below V3: linear


def test_seat_coupling_is_the_dri_model():
    from atb_neck_ros.injury import dri
    eff = {"slip_joint": {"k1": 8756.34, "c1": 262.69},
           "seat_coupling": {"omega": 52.9, "zeta": 0.224}}
    model = build(ModelSpec(eff))
    t = np.arange(0.0, 0.5, 1e-4)
    dv = 1.0                                        # m/s in a 2 ms rectangular pulse
    fz = np.where((t >= 0.1) & (t < 0.102), G + dv / 0.002, G)
    r = simulate(model, t, np.c_[0 * t, 0 * t, fz])
    # torso-minus-seat displacement of the coupling = −δ of the DRI model
    dri_model = 52.9 ** 2 * (-r.torso_dz).max() / G
    assert dri_model == pytest.approx(dri(t, fz)[0], rel=5e-3)
    assert dri_model == pytest.approx(3.96 * dv, rel=0.01)


def test_plausibility_haversine_chest_pulse():
    model = build(ModelSpec({"slip_joint": {"k1": 8756.34, "c1": 262.690},
                             "slip_hardening": {"k2": 689476.0}}))
    t, f = haversine_drive(peak_g=11.26, dur=0.160, t_start=0.1)
    r = simulate(model, t, f)
    k = int(np.argmax(r.head_fz))
    assert 15.0 <= r.head_fz[k] / G <= 17.0
    assert 0.075 <= t[k] - 0.1 <= 0.090


def test_upper_neck_load_newton_and_signs():
    """Head pitch locked: neck axial force = −m_head·f_head,z; seated at rest: compression and
    flexion (head CG forward of the OC)."""
    model = build(ModelSpec({"slip_joint": {"k1": 8756.34, "c1": 262.690},
                             "neck_pitch": REGISTRY["neck_pitch"].typical()}))
    t, f = haversine_drive(seated_until=0.05, x_frac=0.2)
    r = simulate(model, t, f)
    assert np.allclose(r.neck_fz, -L7.head_mass * r.head_fz, rtol=1e-3, atol=1e-9)
    assert r.neck_fz[0] == pytest.approx(-L7.head_mass * G, rel=1e-3)
    assert r.neck_my[0] == pytest.approx(L7.head_mass * G * L7.oc_to_head_cg[0], rel=0.05)


def test_helmet_mass_parallel_axis():
    from atb_neck_ros.model.effects import helmet_mass
    seg = helmet_mass.EFFECT.segments({"dm": 1.0, "dx": 0.1, "dz": 0.0}, L7)
    m = L7.head_mass + 1.0
    cx = 0.1 / m
    assert seg.head_mass == pytest.approx(m)
    assert seg.oc_to_head_cg[0] == pytest.approx(L7.oc_to_head_cg[0] + cx)
    assert seg.head_inertia == pytest.approx(L7.head_inertia + L7.head_mass * cx ** 2
                                             + (0.1 - cx) ** 2)
    assert seg.oc_to_head_imu == L7.oc_to_head_imu


def test_onset_is_interpolated():
    model = build(ModelSpec({"slip_joint": {"k1": 8756.34, "c1": 262.69}}))
    t = np.arange(0.0, 0.1, 1e-3)
    fz = np.clip((t - 0.02) * 1000.0, 0, None)     # ramp 1000 m/s² per s... per ms
    r = simulate(model, t, np.c_[0 * t, 0 * t, fz])
    assert r.t_on == pytest.approx(0.02 + 2 * G / 1000.0, abs=1e-9)


def test_active_muscle_starts_after_delay():
    eff = {"slip_joint": {"k1": 8756.34, "c1": 262.69},
           "active_muscle": {"t_delay": 0.03, "tau": 0.02, "K_m": 1e4, "C_m": 200.0}}
    t, f = haversine_drive()
    r = simulate(build(ModelSpec(eff)), t, f)
    before = t < r.t_on + 0.03
    assert np.all(r.activation[before] == 0.0)
    k = np.searchsorted(t, r.t_on + 0.03 + 0.02)
    assert r.activation[k] == pytest.approx(1 - math.exp(-(t[k] - r.t_on - 0.03) / 0.02))
