"""A driven segment that rotates (docs/design.md §4): the torso pitches with the drive IMU's
pitch rate Ω, its specific force is read in that rotating frame.

Checked against physics derived independently of ``model.chain``: a rigid chain on a base
pitching at a constant rate / constant angular acceleration (closed form), and the free chain
against an inertial-frame formulation (positions in the seat frame, Jacobians and the
velocity-dependent accelerations by finite differences, scipy's DOP853), which shares none of
the chain's hand-derived terms (no Coriolis, Euler or centripetal formula)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from atb_neck_ros.model import FIELD, ModelSpec, Simulator, build, simulate
from atb_neck_ros.model.effects.pitch_joint import atb_torque
from atb_neck_ros.model.segments import G, L7

HEAD = dict(S1=40.0, S2=0.0, S3=0.0, S4=1.0, S5=1.0, V1=0.5, V2=0.0, V3=0.1)
NECK = dict(S1=150.0, S2=0.0, S3=0.0, S4=1.0, S5=1.0, V1=1.0, V2=0.0, V3=0.1)
SLIP = {"k1": 8756.34, "c1": 120.0}


def R(phi, v):
    """Rotation about +y by φ (tips +z toward +x), written here from its definition."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([v[0] * c + v[1] * s, -v[0] * s + v[1] * c])


def test_rigid_chain_on_a_base_pitching_at_constant_rate_closed_form():
    """All joints locked, torso origin fixed in free fall (f_T = 0), Ω constant: the head IMU
    point at r (torso frame) reads −Ω²·r (centripetal), its rate is Ω, its pitch Ω·t."""
    model = build(ModelSpec({}))
    t = np.arange(0, 0.2, 1e-3)
    om = 12.0                                            # rad/s
    res = simulate(model, t, np.zeros((len(t), 3)), pitch_rate=np.full(len(t), om))
    r = np.add(L7.c7t1_to_oc, L7.oc_to_head_imu)
    assert np.allclose(res.head_fx, -om * om * r[0], rtol=0, atol=1e-9)
    assert np.allclose(res.head_fz, -om * om * r[1], rtol=0, atol=1e-9)
    assert np.allclose(res.head_rate, om, atol=1e-12)
    assert np.allclose(res.head_pitch, om * t, atol=1e-9)
    assert np.allclose(res.torso_pitch, om * t, atol=1e-9)


def test_rigid_chain_with_constant_angular_acceleration_closed_form():
    """Ω = α·t: the IMU point reads the Euler and centripetal terms α·P·r − Ω²·r, and the
    upper-neck moment carries I_H·α plus the head CG's inertial force about the OC."""
    model = build(ModelSpec({}))
    t = np.arange(0, 0.1, 5e-4)
    alpha = 300.0                                        # rad/s²
    res = simulate(model, t, np.zeros((len(t), 3)), pitch_rate=alpha * t)
    r = np.add(L7.c7t1_to_oc, L7.oc_to_head_imu)
    om = alpha * t
    # P·(x, z) = (z, −x)
    assert np.allclose(res.head_fx[1:], (alpha * r[1] - om * om * r[0])[1:], atol=1e-9)
    assert np.allclose(res.head_fz[1:], (-alpha * r[0] - om * om * r[1])[1:], atol=1e-9)
    assert np.allclose(res.head_pitch, 0.5 * alpha * t * t, atol=1e-9)
    rc = np.add(L7.c7t1_to_oc, L7.oc_to_head_cg)
    v = np.array(L7.oc_to_head_cg)
    ax, az = alpha * rc[1] - om * om * rc[0], -alpha * rc[0] - om * om * rc[1]
    Fx, Fz = L7.head_mass * ax, L7.head_mass * az          # neck on head
    my = -(L7.head_inertia * alpha + v[1] * Fx - v[0] * Fz)
    assert np.allclose(res.neck_my[1:], my[1:], atol=1e-9)


def _inertial_reference(model_p, om0, alpha, t_end, fz_seat, q0):
    """The free chain (s, θ1, θ2) under gravity, the torso origin fixed in the seat frame and
    the torso pitched by β(t) = Ω0·t + α·t²/2, from the Lagrange equations in the seat frame:
    Σ J_iᵀ m_i (J_i·q̈ + b_i + g⃗) + Σ I_i (ψ̈_i)·∂ψ_i/∂q = Q_joint, J_i and b_i by finite
    differences of the seat-frame positions."""
    seg = L7
    k1, c1 = model_p["slip_joint"]["k1"], model_p["slip_joint"]["c1"]
    hp, np_ = model_p["head_pitch"], model_p["neck_pitch"]
    g_vec = np.array([0.0, -fz_seat])            # gravity in the seat frame (z up)

    def beta(t):
        return om0 * t + 0.5 * alpha * t * t

    def positions(q, t):
        s, th1, th2 = q
        b = beta(t)
        p1 = np.array([0.0, -s])
        neck = p1 + R(th1, seg.c7t1_to_neck_cg)
        head = p1 + R(th1, seg.c7t1_to_oc) + R(th1 + th2, seg.oc_to_head_cg)
        return R(b, neck), R(b, head)

    def rhs(t, y):
        q, qd = y[:3], y[3:]
        h = 1e-5
        J = [np.zeros((2, 3)), np.zeros((2, 3))]
        for j in range(3):
            dq = np.zeros(3)
            dq[j] = h
            plus, minus = positions(q + dq, t), positions(q - dq, t)
            for i in range(2):
                J[i][:, j] = (plus[i] - minus[i]) / (2 * h)
        hh = 1e-4
        plus, mid, minus = positions(q + qd * hh, t + hh), positions(q, t), \
            positions(q - qd * hh, t - hh)
        b = [(plus[i] - 2 * mid[i] + minus[i]) / hh ** 2 for i in range(2)]
        m = (seg.neck_mass, seg.head_mass)
        inertia = (seg.neck_inertia, seg.head_inertia)
        e = (np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 1.0]))   # ∂ψ_i/∂q
        M = sum(m[i] * J[i].T @ J[i] + inertia[i] * np.outer(e[i], e[i]) for i in range(2))
        F = -sum(m[i] * J[i].T @ (b[i] - g_vec) + inertia[i] * alpha * e[i] for i in range(2))
        Q = np.array([-(k1 * q[0] + c1 * qd[0]),
                      atb_torque(q[1], qd[1], *[np_[k] for k in NECK]),
                      atb_torque(q[2], qd[2], *[hp[k] for k in HEAD])])
        return np.concatenate([qd, np.linalg.solve(M, F + Q)])

    return lambda t: solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, np.zeros(3)]),
                               method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True).sol(t)


@pytest.mark.parametrize("om0,alpha", [(0.0, 200.0), (8.0, 0.0), (-5.0, 150.0)])
def test_free_chain_on_a_rotating_base_matches_an_inertial_frame_formulation(om0, alpha):
    """Slip, neck and head pitch free; the torso pivots about its origin at Ω = Ω0 + α·t under
    1 G. The drive the torso IMU reads: f_T = R(−β)·(0, g) (rotating frame, origin at rest)."""
    spec = {"slip_joint": SLIP, "neck_pitch": NECK, "head_pitch": HEAD}
    model = build(ModelSpec({k: dict(v) for k, v in spec.items()}, max_step=1e-4))
    t = np.arange(0.0, 0.12, 2e-4)
    beta = om0 * t + 0.5 * alpha * t * t
    f = np.zeros((len(t), 3))
    f[:, 0], f[:, 2] = -G * np.sin(beta), G * np.cos(beta)   # R(−β)·(0, g): to_body
    res = simulate(model, t, f, pitch_rate=om0 + alpha * t)
    q0 = np.array([res.slip[0], res.theta1[0], res.theta2[0]])    # the model's equilibrium
    ref = _inertial_reference(spec, om0, alpha, t[-1], G, q0)(t)
    for k, name in enumerate(("slip", "theta1", "theta2")):
        got = res.data[:, FIELD[name]]
        assert np.max(np.abs(got - ref[k])) < 1e-6 * max(1.0, np.max(np.abs(ref[k]))), name
    assert np.allclose(res.head_pitch, beta + res.theta1 + res.theta2, atol=1e-12)


def test_no_rotation_is_the_non_rotating_model_to_the_bit():
    """A zero pitch rate gives exactly the results without one (compiled and Python)."""
    spec = ModelSpec({"slip_joint": SLIP, "neck_pitch": NECK, "head_pitch": HEAD,
                      "seat_coupling": {"omega": 52.9, "zeta": 0.224}})
    model = build(spec)
    t = np.arange(0, 0.2, 1e-3)
    f = np.zeros((len(t), 3))
    f[:, 2] = G + 80.0 * np.exp(-((t - 0.1) / 0.02) ** 2)
    f[:, 0] = 20.0 * np.exp(-((t - 0.12) / 0.01) ** 2)
    for stepping in ("compiled", "python"):
        a = simulate(model, t, f, stepping=stepping).data
        b = simulate(model, t, f, stepping=stepping, pitch_rate=np.zeros(len(t))).data
        assert np.array_equal(a, b), stepping


def test_streaming_step_with_a_pitch_rate_equals_the_batch_run():
    """The node's step (compiled and Python) and simulate agree on a rotating drive."""
    spec = ModelSpec({"slip_joint": SLIP, "head_pitch": HEAD})
    model = build(spec)
    t = np.arange(0, 0.15, 1e-3)
    w = 10.0 * np.sin(20 * t)
    f = np.zeros((len(t), 3))
    f[:, 2] = G
    want = simulate(model, t, f, pitch_rate=w).data
    for stepping in ("compiled", "python"):
        sim = Simulator(model, stepping)
        got = np.array([sim.step(tk, *fk, wk) for tk, fk, wk in zip(t, f, w)])
        assert np.allclose(got, want, rtol=1e-10, atol=1e-10), stepping
