"""The L7 reconstruction: truth model, drive, sensors, and its calibration to the thesis.

Published targets (thesis ch. 5–6, docs/design.md §4.4; time from impact, Z gravity removed):
seat Z 10.0 G; chest Z 11.26 G; head Z 15.66 G at 81 ms; head X 2.43 G at 61 ms; head Y 2.76 G
at 111 ms; head rotation 2.86°; mask displacement 1.585 in at 94 ms; chest 0.544 in at 86 ms;
and driven by the chest, model (iii): 15.01 G at 80 ms, head displacement 1.2 in; model (i):
head rotation 75.25°.
"""

from __future__ import annotations

import numpy as np

from ..model import G, ModelSpec, build, simulate
from ..model.chain import mask_target_z
from ..model.segments import IMU_TO_MASK_TARGET, IN
from .pulses import bump, drop_pulse

DT = 1e-3                   # accelerometers, 1 kHz
DT_LOCAM = 2e-3             # photogrammetry, 500 frames/s
SEATED, T_IMPACT, T_END = 0.15, 0.15 + 0.145, 0.15 + 0.145 + 0.6
SLIP_III = {"slip_joint": {"k1": 8756.34, "c1": 262.690}, "slip_hardening": {"k2": 689476.0}}
HEAD_PITCH_FIXED = dict(S2=1854.54, S3=0.0, S4=0.7, S5=0.436332, V2=0.0, V3=0.1)
LATERAL = dict(t_peak=0.111, width=0.070, amplitude=2.76 * G)   # out-of-plane head Y

# calibrated by calibrate() (see `atb-neck make-bags --calibrate`); fixed so bags are stable
CALIBRATED = {
    "rise": 0.075821,
    "fall": 0.08108,
    "jerk": 0.047245,
    "hold": 0.000736,
    "x_amp": 19.458057,
    "x_peak": 0.050006,
    "x_width": 0.234059,
    "omega": 91.995792,
    "zeta": 0.40352,
    "t_delay": 0.054197,
    "tau": 0.030133,
    "K_m": 42472.37353,
    "C_m": 302.671107,
    "S1": 27.730312,
    "V1": 7.441032,
    "seat_peak_G": 10.077247,
    "c2": 543.636917,
    "mask_dx": IMU_TO_MASK_TARGET[0],     # the model's mask geometry (calibrated with it)
    "mask_dz": IMU_TO_MASK_TARGET[1],
    "spike_G": 1.960771,
    "spike_width": 0.028853,
}
TARGETS = {  # name: (value, scale used by the calibration: about a third of the test tolerance)
    "seat_z_G": (10.0, 0.1), "chest_z_G": (11.26, 0.067),
    "head_z_G": (15.66, 0.06), "head_z_ms": (81.0, 0.4),
    "head_x_G": (2.43, 0.1), "head_x_ms": (61.0, 0.8),
    "rotation_deg": (2.86, 0.1),
    "mask_in": (1.585, 0.033), "mask_ms": (94.0, 0.7),
    "chest_in": (0.544, 0.0167), "chest_ms": (86.0, 1.67),
    "iii_z_G": (15.01, 0.133), "iii_z_ms": (80.0, 1.0), "iii_slip_in": (1.2, 0.08),
}
# reported by measures(), not fitted: model (i) is chaotic in its start (zero stiffness)
REPORTED = ("i_rotation_deg",)


def truth_spec(p) -> ModelSpec:
    """The subject: thesis model (iii) (its fitted slip values) plus the effects the thesis
    evidences and the baseline lacks."""
    eff = {k: dict(v) for k, v in SLIP_III.items()}
    eff["active_muscle"] = {k: p[k] for k in ("t_delay", "tau", "K_m", "C_m")}
    eff["head_pitch"] = dict(HEAD_PITCH_FIXED, S1=p["S1"], V1=p["V1"])
    eff["seat_coupling"] = {"omega": p["omega"], "zeta": p["zeta"]}
    if p.get("c2"):
        eff["slip_quadratic_damping"] = {"c2": p["c2"]}
    return ModelSpec(eff)


def seat_drive(t, p):
    fz = drop_pulse(t, T_IMPACT, p.get("seat_peak_G", 10.0), p["rise"], p["fall"], SEATED, jerk=p["jerk"],
                    hold=p["hold"])
    if p.get("spike_G"):          # impact transient of the plunger entering the water
        fz = fz + bump(t - T_IMPACT, 0.5 * p["spike_width"], p["spike_width"], p["spike_G"] * G)
    fx = bump(t - T_IMPACT, p["x_peak"], p["x_width"], p["x_amp"])
    return np.c_[fx, np.zeros_like(t), fz]


def _first_peak(t, y, t_ref):
    """Peak value and time (ms from t_ref), parabola through the top three samples, so the
    calibration sees smooth (not 1 ms-stepped) timing."""
    k = int(np.clip(np.argmax(y), 1, len(y) - 2))
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    d = 0.5 * (a - c) / den if den < 0 else 0.0
    return float(b - 0.25 * (a - c) * d), (t[k] + d * (t[k + 1] - t[k]) - t_ref) * 1e3


def truth(p, t=None, spec=None):
    """Noise-free truth: (t, seat drive, truth result, chest disp m, mask disp m); ``spec``
    replaces :func:`truth_spec` (a cohort subject's own model on the same drop)."""
    t = np.arange(0.0, T_END, DT) if t is None else t
    f = seat_drive(t, p)
    # the general Python path, as the committed bag was written: the compiled kernel agrees
    # to 1e-12, not bit for bit, and the bag must regenerate bit for bit (make-bags)
    r = simulate(build(truth_spec(p) if spec is None else spec), t, f, stepping="python")
    k0 = int(np.searchsorted(t, T_IMPACT))
    chest_disp = -(r.torso_dz - r.torso_dz[k0])                    # down +, from impact
    mask_z = mask_target_z(r.head_dz, r.head_pitch,
                           (p['mask_dx'], p['mask_dz']) if 'mask_dx' in p else None)
    mask_disp = chest_disp - (mask_z - mask_z[k0])
    return t, f, r, chest_disp, mask_disp


def measures(p) -> dict:
    """The published quantities of a truth run (and model iii on its chest), noise-free."""
    t, f, r, chest_disp, mask_disp = truth(p)
    m = {}
    m["seat_z_G"] = f[:, 2].max() / G - 1
    m["chest_z_G"] = r.torso_fz.max() / G - 1
    v, ms = _first_peak(t, r.head_fz, T_IMPACT)
    m["head_z_G"], m["head_z_ms"] = v / G - 1, ms
    v, ms = _first_peak(t, r.head_fx, T_IMPACT)
    m["head_x_G"], m["head_x_ms"] = v / G, ms
    # the thesis integrated the head's angular acceleration twice: rotation from the start
    m["rotation_deg"] = float(np.degrees(np.abs(r.head_pitch - r.head_pitch[0]).max()))
    v, ms = _first_peak(t, mask_disp, T_IMPACT)
    m["mask_in"], m["mask_ms"] = v / IN, ms
    v, ms = _first_peak(t, chest_disp, T_IMPACT)
    m["chest_in"], m["chest_ms"] = v / IN, ms
    chest = np.c_[r.torso_fx, np.zeros_like(t), r.torso_fz]
    r3 = simulate(build(ModelSpec(SLIP_III)), t, chest)
    v, ms = _first_peak(t, r3.head_fz, T_IMPACT)
    m["iii_z_G"], m["iii_z_ms"], m["iii_slip_in"] = v / G - 1, ms, r3.slip.max() / IN
    gebod = dict(S1=0.0, S2=1854.54, S3=0.0, S4=0.7, S5=0.436332, V1=0.647362, V2=0.0, V3=0.1)
    r1 = simulate(build(ModelSpec({"neck_pitch": gebod, "head_pitch": dict(gebod)})), t, chest)
    m["i_rotation_deg"] = float(np.degrees(np.abs(r1.head_pitch).max()))   # from upright
    return m


BOUNDS = dict(rise=(0.03, 0.12), fall=(0.02, 0.25), jerk=(0.0, 1.0), hold=(0.0, 0.06),
              x_amp=(0.0, 5 * G), x_peak=(0.02, 0.12), x_width=(0.02, 0.25),
              omega=(40.0, 120.0), zeta=(0.05, 0.9), t_delay=(0.010, 0.060),
              tau=(0.005, 0.1), K_m=(0.0, 5e4), C_m=(0.0, 1000.0), S1=(20.0, 3000.0),
              V1=(0.3, 20.0), seat_peak_G=(9.8, 10.25), c2=(0.0, 5000.0),
              mask_dx=(0.03, 0.15), mask_dz=(-0.10, 0.05), spike_G=(0.0, 6.0),
              spike_width=(0.004, 0.03))


def calibrate(start=None, verbose=True):
    """Fit the reconstruction's free values to TARGETS (bounded least squares)."""
    from scipy.optimize import least_squares
    keys = list(BOUNDS)
    start = dict(CALIBRATED if start is None else start)
    lo = np.array([BOUNDS[k][0] for k in keys])
    hi = np.array([BOUNDS[k][1] for k in keys])
    scale = hi - lo

    def resid(z):
        p = dict(zip(keys, lo + z * scale))
        m = measures(p)
        return np.array([(m[k] - v) / s for k, (v, s) in TARGETS.items()])
    # the committed CALIBRATED came from this with restarts from earlier optima

    z0 = (np.array([start[k] for k in keys]) - lo) / scale
    sol = least_squares(resid, np.clip(z0, 0, 1), bounds=(0, 1), diff_step=1e-3,
                        max_nfev=400, verbose=2 if verbose else 0)
    return dict(zip(keys, (lo + sol.x * scale).tolist())), sol
