"""Writing the synthetic bags: the L7 reconstruction and the hidden-effect test bags.

Sensor model: accelerometer white noise σ = 0.02 G, gyro σ = 0.005 rad/s, photogrammetry
σ = 0.2 mm; covariances filled per REP-145 (variance on the diagonal). Seeded: same bytes
every run.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import yaml

from .. import bagio
from ..model import FIELD, G, ModelSpec, build, simulate
from ..model.measurement import apply as apply_measurement, base_excited, linear_measurement
from . import l7
from .pulses import bump, drop_pulse
from ..topics import CHEST_IMU, CHEST_POSITION, HEAD_IMU, HEAD_POSITION, SEAT_IMU

ACC_SIGMA = 0.02 * G        # m/s²
GYRO_SIGMA = 0.005          # rad/s
POS_SIGMA = 0.2e-3          # m
MASK_TARGET = (0.10, 0.0, 0.80)     # m, seat frame at rest (mask fiducial)
CHEST_TARGET = (0.12, 0.0, 0.45)    # m, seat frame at rest (chest fiducial)


def _imu_noise(rng, n):
    return rng.normal(0.0, ACC_SIGMA, (n, 3)), rng.normal(0.0, GYRO_SIGMA, (n, 3))


def _write(path, rng, t, seat, chest, head_lin, head_ang, custom, positions=None):
    imus = {}
    for topic, lin, ang, frame in ((SEAT_IMU, seat, None, "seat"),
                                   (CHEST_IMU, chest, None, "chest"),
                                   (HEAD_IMU, head_lin, head_ang, "head")):
        if lin is None:
            continue
        na, ng = _imu_noise(rng, len(t))
        imus[topic] = (t, lin + na, (np.zeros_like(lin) if ang is None else ang) + ng, frame)
    points = {}
    for topic, (tp, xyz) in (positions or {}).items():
        points[topic] = (tp, xyz + rng.normal(0.0, POS_SIGMA, xyz.shape), "seat")
    bagio.write_sensor_bag(path, imus, points, custom, lin_var=ACC_SIGMA ** 2,
                           ang_var=GYRO_SIGMA ** 2)


def make_l7(path, seed=7, params=None):
    """bags/l7_drop_10g: the reconstruction (docs/design.md §3 topics, 1 kHz IMUs, 500 Hz LOCAM)."""
    p = dict(l7.CALIBRATED if params is None else params)
    t, f, r, chest_disp, mask_disp = l7.truth(p)
    rng = np.random.default_rng(seed)
    custom = {
        "provenance": bagio.RECONSTRUCTION_NOTE,
        "test_time_zero_ns": str(int(round(l7.T_IMPACT * 1e9))),
        "subject": "L7 (thesis ch. 5), 10 G drop-tower test, HGU-26/P helmet + MBU-5/P mask",
        "generator": "atb-neck make-bags (atb_neck_ros.synth), seed %d" % seed,
        "truth_model": "l7_slip + seat_coupling + active_muscle + head_pitch; lateral head Y "
                       "bump (out of plane)",
    }
    write_drop(path, rng, t, f, r, chest_disp, mask_disp, l7_lateral(t), custom)


def write_drop(path, rng, t, f, r, chest_disp, mask_disp, head_y, custom):
    """A drop-tower bag from a truth run: seat, chest and head IMUs (1 kHz), mask and chest
    photogrammetry (500 Hz), sensor noise on every channel (module docstring)."""
    head_lin = np.c_[r.head_fx, head_y, r.head_fz]
    head_ang = np.c_[np.zeros_like(t), r.head_rate, np.zeros_like(t)]
    chest = np.c_[r.torso_fx, np.zeros_like(t), r.torso_fz]
    tp = np.arange(0.0, l7.T_END, l7.DT_LOCAM)
    k = np.searchsorted(t, tp)
    k = np.clip(k, 0, len(t) - 1)
    k0 = int(np.searchsorted(t, l7.T_IMPACT))
    mask = np.array(MASK_TARGET) + np.c_[r.head_dx[k] - r.head_dx[k0], 0 * k, -mask_disp[k]]
    chest_p = np.array(CHEST_TARGET) + np.c_[0 * k, 0 * k, -chest_disp[k]]
    _write(path, rng, t, f, chest, head_lin, head_ang, custom,
           {HEAD_POSITION: (tp, mask), CHEST_POSITION: (tp, chest_p)})


def l7_lateral(t):
    return bump(t - l7.T_IMPACT, l7.LATERAL["t_peak"], l7.LATERAL["width"],
                l7.LATERAL["amplitude"])


# Hidden-effect bags: l7_slip driven by /seat/imu plus exactly one effect (or none).
HIDDEN = [
    # name, effect, params, pulse (peak G, rise s, fall s, jerk, hold s)
    ("hidden_muscle", "active_muscle",
     {"t_delay": 0.025, "tau": 0.015, "K_m": 20000.0, "C_m": 150.0}, (10.0, 0.07, 0.12, 0.2, 0.0)),
    ("hidden_seat", "seat_coupling", {"omega": 60.0, "zeta": 0.3}, (8.0, 0.05, 0.10, 0.5, 0.01)),
    ("hidden_helmet", "helmet_mass", {"dm": 1.5, "dx": 0.06, "dz": 0.05},
     (12.0, 0.06, 0.14, 0.0, 0.02)),
    ("hidden_qdamp", "slip_quadratic_damping", {"c2": 2500.0}, (11.0, 0.04, 0.09, 0.6, 0.0)),
    ("hidden_neck", "neck_pitch", {"S1": 400.0, "S2": 1854.54, "S3": 0.0, "S4": 0.7,
                                   "S5": 0.436332, "V1": 2.0, "V2": 0.0, "V3": 0.1},
     (9.0, 0.06, 0.12, 0.3, 0.01)),
    ("hidden_head", "head_pitch", {"S1": 150.0, "S2": 1854.54, "S3": 0.0, "S4": 0.7,
                                   "S5": 0.436332, "V1": 1.5, "V2": 0.0, "V3": 0.1},
     (7.0, 0.05, 0.11, 0.4, 0.0)),
    ("hidden_none", None, None, (6.0, 0.08, 0.16, 0.1, 0.03)),
]


def _drive(pulse):
    """Drive stamps and seat specific force (z only) of a hidden bag's pulse."""
    peak, rise, fall, jerk, hold = pulse
    t = np.arange(0.0, l7.T_END, l7.DT)
    fz = drop_pulse(t, l7.T_IMPACT, peak, rise, fall, l7.SEATED, jerk=jerk, hold=hold)
    return t, np.c_[np.zeros_like(t), np.zeros_like(t), fz]


def _pulse_truth(pulse):
    peak, rise, fall, jerk, hold = pulse
    return {"peak_G": peak, "pulse": {"rise_s": rise, "fall_s": fall, "jerk": jerk,
                                      "hold_s": hold}}


def _write_hidden(path, rng, t, f, head_fx, head_fz, head_rate):
    """A hidden bag: seat and head IMUs (with sensor noise), impact time, no truth."""
    zero = np.zeros_like(t)
    if path.exists():
        shutil.rmtree(path)
    custom = {"test_time_zero_ns": str(int(round(l7.T_IMPACT * 1e9))),
              "provenance": "synthetic test record (hidden effect, see the test manifest)"}
    _write(path, rng, t, f, None, np.c_[head_fx, zero, head_fz], np.c_[zero, head_rate, zero],
           custom)


def make_hidden(out_dir, seed=11):
    """Hidden-effect bags + the test-only truth manifest (read only by test assertions)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    manifest = {}
    rng = np.random.default_rng(seed)
    for name, effect, params, pulse in HIDDEN:
        t, f = _drive(pulse)
        eff = {k: dict(v) for k, v in l7.SLIP_III.items()}
        if effect:
            eff[effect] = dict(params)
        r = simulate(build(ModelSpec(eff)), t, f, stepping="python")   # bit for bit, as l7.truth
        _write_hidden(out_dir / name, rng, t, f, r.head_fx, r.head_fz, r.head_rate)
        manifest[name] = {"effect": effect, "params": params, **_pulse_truth(pulse)}
    (out_dir / "manifest.yaml").write_text(
        "# TEST-ONLY truth of the hidden-effect bags. Nothing outside test/ may read this.\n"
        + yaml.safe_dump(manifest, sort_keys=False))


# Hidden sensor-mount bags: l7_slip, and the head IMU on a resonant base-excited mount (docs/design.md
# §8.2) — an effect outside the built-in library (the example plugin sensor_mount).
MOUNTS = [
    # name, mount (frequency Hz, damping ratio), pulse (peak G, rise s, fall s, jerk, hold s)
    ("hidden_mount_40", (40.0, 0.15), (10.0, 0.05, 0.10, 0.3, 0.0)),
    ("hidden_mount_25", (25.0, 0.30), (9.0, 0.06, 0.12, 0.2, 0.01)),
    ("hidden_mount_60", (60.0, 0.10), (11.0, 0.045, 0.10, 0.4, 0.0)),
]


def make_mounts(out_dir, seed=13):
    """Sensor-mount bags + their test-only truth manifest (read only by test assertions)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    manifest = {}
    rng = np.random.default_rng(seed)
    for name, (f_hz, zeta), pulse in MOUNTS:
        t, f = _drive(pulse)
        r = simulate(build(ModelSpec({k: dict(v) for k, v in l7.SLIP_III.items()})), t, f)
        omega = 2.0 * np.pi * f_hz
        mount = linear_measurement(*base_excited(omega, zeta), ("head_fx", "head_fz"))
        data = apply_measurement([mount], FIELD, r.data.copy())
        _write_hidden(out_dir / name, rng, t, f, data[:, FIELD["head_fx"]],
                      data[:, FIELD["head_fz"]], r.head_rate)
        manifest[name] = {"effect": "sensor_mount",
                          "params": {"omega": float(omega), "zeta": zeta},
                          "frequency_hz": f_hz, **_pulse_truth(pulse)}
    (out_dir / "manifest.yaml").write_text(
        "# TEST-ONLY truth of the sensor-mount bags. Nothing outside test/ may read this.\n"
        + yaml.safe_dump(manifest, sort_keys=False))


def make_all(root, calibrate=False):
    root = Path(root)
    params = None
    if calibrate:
        params, _ = l7.calibrate()
        print("calibrated:", params)
    l7_path = root / "bags" / "l7_drop_10g"
    if l7_path.exists():
        shutil.rmtree(l7_path)
    make_l7(l7_path, params=params)
    make_hidden(root / "test" / "data" / "hidden")
    make_mounts(root / "test" / "data" / "hidden_mount")
    return l7_path
