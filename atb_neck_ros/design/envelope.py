"""Helmet design envelope: how much added head mass, where, is safe at which drive (docs/design.md §9.2).

The question of the thesis's program (ch. 1): "to develop limiting design criteria for future
helmet/helmet-mounted systems". Freivalds and McCauley asked it of the 15-segment ATB with three
added masses, three CG offsets and three initial head/neck angles; here the fitted planar model
answers it over any grid. Pure functions, in the order the command calls them:

grid (:func:`parse_grid`) → drives (:func:`pulse_drive`, :func:`bag_drive`) → cases
(:func:`make_cases`, :func:`case_spec`) → one row per case (:func:`run_case`) → limits
(:func:`limits`); confidence from a fit's covariance (:func:`sample_params`,
:func:`margin_quantiles`).

Readings (stated in the README):

* added mass: the ``helmet_mass`` effect (dm, dx, dz; offsets in the head frame from the head
  CG). A ``helmet_mass`` already in the config is the subject's own helmet: it is folded into
  the head segment (the same parallel-axis rule) and the grid's mass is added on top, its
  offsets measured from that combined head CG;
* posture: the resting angle θ0 of one pitch joint (``posture_joint``; default head_pitch if
  enabled, else neck_pitch), in degrees, replacing the config's θ0; the head starts in static
  equilibrium about it;
* a case passes when every margin is ≥ 0 (axial, moment, Nij, DRI; docs/design.md §5); with a safety
  factor S when every load is ≤ its limit / S (utilisation ≤ 1/S);
* max head rotation is the rotation from the initial (equilibrium) posture.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from itertools import product

import numpy as np

from ..analysis.evaluation.runs import injury_of
from ..errors import UserError
from ..injury import MODES, dri, tolerance_set
from ..injury.brinkley import brinkley
from ..injury.risk import risk_functions
from ..model import G, ModelSpec, build, simulate
from ..model.effects import REGISTRY
from ..synth import l7
from ..synth.pulses import drop_pulse
from ..topics import SEAT_IMU

COLUMNS = ("dm_kg", "dx_m", "dz_m", "posture_deg", "drive", "head_peak_g", "nij_peak",
           "nij_mode", "margin_axial_N", "margin_moment_Nm", "margin_nij", "margin_dri",
           "max_compression_m", "max_head_rotation_deg")          # docs/design.md §9.2, in this order
# after the contract's columns (docs/design.md §9.2): the field's yardsticks (injury/brinkley.py, injury/risk.py) and the
# helmet CG in the frame the command was given (design/frames.py)
FIELD_COLUMNS = ("margin_beta",) + tuple(f"risk_{n}" for n in risk_functions())
FRAME_COLUMNS = ("cg_frame", "cg_x_m", "cg_z_m")
MARGINS = ("margin_axial_N", "margin_moment_Nm", "margin_nij", "margin_dri")
CRITERIA = ("axial", "moment", "nij", "dri")   # utilisation u_<c> = load / limit; pass: u ≤ 1
NECK = CRITERIA[:3]     # what the helmet changes (DRI is the seat pulse's, the same for all)
CRITERION_WORDS = {"axial": "upper-neck axial force", "moment": "upper-neck moment",
                   "nij": "peak Nij", "dri": "seat pulse DRI"}


def limiting_words(row: dict, criteria=CRITERIA) -> str:
    """The criterion nearest its limit in a case row, for a verdict line: "seat pulse DRI at
    1.06× its limit" (utilisation u = load / limit; > 1 fails)."""
    c = max(criteria, key=lambda k: row[f"u_{k}"])
    u = row[f"u_{c}"]
    return f"{CRITERION_WORDS[c]} at {u:.2f}× its limit"


PITCH_JOINTS = ("head_pitch", "neck_pitch")

# The pulse family of the thesis's drop (the L7 reconstruction's seat): seated 1 G, released,
# 145 ms of free fall, then a haversine (sin² rise, cos² fall) decelerator pulse.
FREE_FALL = l7.T_IMPACT - l7.SEATED          # s
RISE, FALL = l7.CALIBRATED["rise"], l7.CALIBRATED["fall"]
SEATED = 0.02                                 # s at 1 G before release (equilibrium is static)
# s simulated after the pulse: the latest minimum margin seen over 8-20 G pulses and the
# extreme grid corners (the moment rebound) comes 30 ms after the pulse ends
AFTER = 0.10
RATE = 1000.0                                 # Hz, the L7 accelerometer rate


# -- grids ---------------------------------------------------------------------------------
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def parse_grid(text: str, what: str = "grid") -> np.ndarray:
    """``A:B:STEP`` (A to B inclusive; B is reached when (B − A)/STEP is whole), a single value
    (a one-point grid) or a comma list ``V1,V2,...`` (docs/design.md §9.2). Raises UserError."""
    s = str(text).strip()
    if re.fullmatch(rf"{_NUM}:{_NUM}:{_NUM}", s):
        a, b, step = (float(v) for v in s.split(":"))
        if not step > 0 or b < a:
            raise UserError(f"{what} {s}: need A ≤ B and STEP > 0 in A:B:STEP")
        n = math.floor((b - a) / step + 1e-9)
        if n > 10000:
            raise UserError(f"{what} {s}: {n + 1} points; at most 10001")
        return np.round(a + step * np.arange(n + 1), 12)
    if re.fullmatch(rf"{_NUM}(?:,{_NUM})*", s):
        vals = np.array([float(v) for v in s.split(",")])
        if len(set(vals.tolist())) != len(vals):
            raise UserError(f"{what} {s}: repeated value")
        return np.sort(vals)
    raise UserError(f"{what} {s!r}: expected A:B:STEP, a value, or V1,V2,...")


# -- drives --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Drive:
    """One drive: stamps t (s), specific force f (N×3, m/s², seat frame), DRI of its seat,
    Brinkley β of its seat per risk level and the level ``margin_beta`` uses."""

    name: str
    t: np.ndarray
    f: np.ndarray
    dri: float
    peak_g: float                 # seat z peak, G with gravity removed
    source: str                   # "pulse" or the bag path
    provenance: str | None = None
    beta: dict | None = None      # {level: max β} (injury.brinkley)
    beta_level: str = "low"
    pitch_rate: np.ndarray | None = None   # rad/s: the driven segment pitches with it (a
    #                                        config's drive_rotation, design.md §4.5)

    def describe(self) -> dict:
        out = {"name": self.name, "source": self.source, "seat_peak_G": self.peak_g,
               "dri": self.dri, "samples": len(self.t),
               "brinkley_beta": self.beta, "brinkley_level": self.beta_level,
               "rotating": self.pitch_rate is not None}
        if self.pitch_rate is not None:
            rot = np.concatenate([[0.0], np.cumsum(0.5 * (self.pitch_rate[1:]
                                                          + self.pitch_rate[:-1])
                                                   * np.diff(self.t))])
            out["driven_segment_rotation_max_deg"] = float(np.degrees(np.abs(rot).max()))
        if self.provenance:
            out["provenance"] = self.provenance
        return out


def _beta(t, f_seat) -> dict:
    return brinkley(t, f_seat)["beta"]


def pulse_drive(peak_g: float, rise: float = RISE, fall: float = FALL,
                rate: float = RATE) -> Drive:
    """The thesis drop's seat pulse: 1 G seated, 145 ms free fall, haversine of ``peak_g`` G
    (gravity removed) rising over ``rise`` s and falling over ``fall`` s (synth/pulses.py)."""
    if not 0 < peak_g <= 60:
        raise UserError(f"--pulse {peak_g:g}: peak must be in (0, 60] G")
    if not (0.002 <= rise <= 1.0 and 0.002 <= fall <= 1.0):
        raise UserError(f"--pulse {peak_g:g},{rise:g},{fall:g}: rise and fall in [0.002, 1] s")
    t_impact = SEATED + FREE_FALL
    t = np.arange(0.0, t_impact + rise + fall + AFTER, 1.0 / rate)
    fz = drop_pulse(t, t_impact, peak_g, rise, fall, seated=SEATED)
    f = np.c_[np.zeros_like(t), np.zeros_like(t), fz]
    default = abs(rise - RISE) < 1e-12 and abs(fall - FALL) < 1e-12
    name = f"pulse_{peak_g:g}G" + ("" if default else f"_r{rise * 1e3:g}ms_f{fall * 1e3:g}ms")
    return Drive(name, t, f, dri(t, fz)[0], float(fz.max() / G - 1.0), "pulse",
                 beta=_beta(t, f))


def parse_pulse(text: str) -> Drive:
    """``PEAK_G[,RISE,FALL]`` (G, s, s) → :func:`pulse_drive`."""
    parts = str(text).split(",")
    try:
        vals = [float(v) for v in parts]
    except ValueError:
        raise UserError(f"--pulse {text!r}: expected PEAK_G[,RISE,FALL] (G, s, s)") from None
    if len(vals) not in (1, 3):
        raise UserError(f"--pulse {text!r}: expected PEAK_G or PEAK_G,RISE,FALL")
    return pulse_drive(*vals)


def scale_pulse(f, seat_fz, peak_g):
    """Scale a recorded pulse to ``peak_g`` G (gravity removed): the z specific force above
    1 G, and the x axis, multiplied by k = peak_g / (the seat's peak − 1 G); seated and
    free-fall parts (≤ 1 G) unchanged, so the record stays continuous.
    ``f`` N×3 (the drive) and ``seat_fz`` (the seat's z) → (scaled f, scaled seat_fz)."""
    peak = float(np.max(seat_fz) / G - 1.0)
    if not peak > 0.5:
        raise UserError(f"--scale: the bag's seat pulse peaks at {peak:.2f} G above 1 G; "
                        "nothing to scale")
    k = peak_g / peak

    def up(z):
        return z + (k - 1.0) * np.maximum(z - G, 0.0)
    f = np.array(f, float)
    f[:, 0] *= k
    f[:, 2] = up(f[:, 2])
    return f, up(np.asarray(seat_fz, float))


def bag_drive(path, topic: str, scale_g: float | None = None, rotating: bool = False) -> Drive:
    """A bag's drive topic (DRI from its /seat/imu when present), optionally scaled;
    ``rotating`` (a config's ``drive_rotation``): with its IMU's pitch rate."""
    from .. import bagio
    bag = bagio.read_bag(path)
    s = bag.get(topic)
    if s.msgtype != "sensor_msgs/msg/Imu" or len(s) < 2:
        raise UserError(f"{path}: drive topic {topic} is not a usable sensor_msgs/msg/Imu stream")
    seat = bag.series.get(SEAT_IMU)
    seat = seat if seat is not None and len(seat) > 1 else s
    t, f = np.asarray(s.t, float), np.asarray(s.values["lin"], float)
    st, sf = np.asarray(seat.t, float), np.asarray(seat.values["lin"], float)
    sz = sf[:, 2]
    name = str(path).rstrip("/").split("/")[-1]
    if scale_g is not None:
        if not 0 < scale_g <= 60:
            raise UserError(f"--scale {scale_g:g}: peak must be in (0, 60] G")
        f, _ = scale_pulse(f, sz, scale_g)       # the drive by the seat's factor
        sf, sz = scale_pulse(sf, sz, scale_g)
        name += f"_x{scale_g:g}G"
    if rotating and scale_g is not None:
        raise UserError("--scale: a rotating drive (drive_rotation) cannot be scaled")
    w = np.asarray(s.values["ang"][:, 1], float) if rotating else None
    return Drive(name, t, f, dri(st, sz)[0], float(sz.max() / G - 1.0), str(path),
                 bag.custom.get("provenance"), beta=_beta(st, sf), pitch_rate=w)


# -- cases ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    dm: float            # kg added
    dx: float            # m, forward of the head CG (head frame)
    dz: float            # m, above the head CG (head frame)
    posture_deg: float   # deg, resting angle of the posture joint (+ flexion)
    drive: int           # index into the drive list


def make_cases(dm, dx, dz, posture, n_drives: int) -> list:
    """Every combination, drive-major (drive, posture, dz, dx, dm)."""
    return [Case(float(m), float(x), float(z), float(p), d)
            for d, p, z, x, m in product(range(n_drives), posture, dz, dx, dm)]


def posture_joint(spec: ModelSpec, requested: str | None = None) -> str | None:
    """The pitch joint a posture acts through: ``requested``, else head_pitch if enabled,
    else neck_pitch if enabled, else None."""
    if requested is not None:
        if requested not in PITCH_JOINTS:
            raise UserError(f"--posture-joint {requested}: one of {', '.join(PITCH_JOINTS)}")
        if requested not in spec.effects:
            raise UserError(f"--posture-joint {requested}: not enabled in the config")
        return requested
    return next((j for j in PITCH_JOINTS if j in spec.effects), None)


def base_spec(spec: ModelSpec) -> ModelSpec:
    """The subject without a grid helmet: a config's own helmet_mass folded into the head."""
    helmet = spec.effects.get("helmet_mass")
    if helmet is None:
        return spec
    seg = REGISTRY["helmet_mass"].segments(helmet, spec.segments)
    return ModelSpec({k: v for k, v in spec.effects.items() if k != "helmet_mass"},
                     spec.onset_threshold, spec.max_step, seg)


def case_spec(base: ModelSpec, case: Case, joint: str | None,
              overrides: dict | None = None) -> ModelSpec:
    """The model of one case: ``base`` (see :func:`base_spec`) + helmet_mass (dm, dx, dz) +
    the posture as θ0 of ``joint``; ``overrides`` {effect: {param: value}} (fit samples)."""
    eff = {k: dict(v) for k, v in base.effects.items()}
    for name, params in (overrides or {}).items():
        eff[name].update(params)
    eff["helmet_mass"] = {"dm": case.dm, "dx": case.dx, "dz": case.dz}
    if case.posture_deg != 0.0 or joint is not None:
        if joint is None:
            raise UserError(f"--posture {case.posture_deg:g}: needs neck_pitch or head_pitch "
                            "enabled in the config (a posture is a pitch joint's θ0)")
        eff[joint]["theta0"] = math.radians(case.posture_deg)
    return ModelSpec(eff, base.onset_threshold, base.max_step, base.segments)


def case_row(result, inj: dict, case: Case, drive: Drive) -> dict:
    """The table row of one simulated case (docs/design.md §9.2 columns + utilisations and peaks)."""
    tol = inj["tolerance"]
    fz, my = result.neck_fz, result.neck_my
    k = int(np.argmax(inj["nij"]))
    axial_limit = np.where(fz < 0.0, tol.compression_limit, tol.tension_limit)
    moment_limit = np.where(my < 0.0, tol.extension_limit, tol.flexion_limit)
    pitch = result.head_pitch
    row = {
        "dm_kg": case.dm, "dx_m": case.dx, "dz_m": case.dz, "posture_deg": case.posture_deg,
        "drive": drive.name,
        "head_peak_g": float(np.hypot(result.head_fx, result.head_fz).max() / G),
        "nij_peak": float(inj["nij"][k]), "nij_mode": MODES[int(inj["mode"][k])],
        "margin_axial_N": float(inj["axial_margin"].min()),
        "margin_moment_Nm": float(inj["moment_margin"].min()),
        "margin_nij": float(inj["nij_margin"].min()),
        "margin_dri": float(tol.dri_limit - drive.dri),
        "max_compression_m": float(result.slip.max()),
        "max_head_rotation_deg": float(np.degrees(np.abs(pitch - pitch[0]).max())),
        # not in cases.csv: what limits() and the factorial table read
        "u_axial": float((np.abs(fz) / axial_limit).max()),
        "u_moment": float((np.abs(my) / moment_limit).max()),
        "u_nij": float(inj["nij"].max() / tol.nij_limit),
        "u_dri": float(drive.dri / tol.dri_limit),
        "my_flexion_peak_Nm": float(max(my.max(), 0.0)),
        "my_extension_peak_Nm": float(max(-my.min(), 0.0)),
        "initial_head_pitch_deg": float(np.degrees(pitch[0])),
        "margin_beta": float(1.0 - drive.beta[drive.beta_level]) if drive.beta else math.nan,
    }
    for name, f in risk_functions().items():        # criterion "nij": the peak Nij
        row[f"risk_{name}"] = f.probability(row["nij_peak"])
    return row


def run_case(spec: ModelSpec, case: Case, drive: Drive, tol_name: str) -> dict:
    """Simulate one case (the model built from ``spec``, see :func:`case_spec`) → its row."""
    result = simulate(build(spec), drive.t, drive.f, pitch_rate=drive.pitch_rate)
    return case_row(result, injury_of(result, tol_name, drive.t), case, drive)


# -- limits --------------------------------------------------------------------------------
def limit_of(rows: list, safety: float, key: str, criteria) -> dict:
    """Largest added mass of one (drive, posture, dx, dz) line, rows sorted by dm."""
    allowed = 1.0 / safety
    util = np.array([[r[key.format(c)] for c in criteria] for r in rows])
    worst = util.max(axis=1)
    ok = worst <= allowed
    dms = [r["dm_kg"] for r in rows]
    n_ok = int(np.argmin(ok)) if not ok.all() else len(ok)     # passing run from the lightest
    out = {"dm_max_grid_kg": dms[n_ok - 1] if n_ok else None, "beyond_grid": bool(ok.all()),
           "limited_by": None, "dm_limit_kg": None}
    if n_ok < len(ok):
        out["limited_by"] = criteria[int(np.argmax(util[n_ok]))]
        if n_ok:
            # linear zero crossing of the worst utilisation between the last pass and first fail
            a, b = worst[n_ok - 1], worst[n_ok]
            x0, x1 = dms[n_ok - 1], dms[n_ok]
            out["dm_limit_kg"] = float(x0 + (allowed - a) / (b - a) * (x1 - x0)) if b > a \
                else float(x0)
    else:
        out["dm_limit_kg"] = dms[-1]
    return out


def limits(rows: list, safety: float = 1.0, key: str = "u_{}", criteria=CRITERIA) -> list:
    """Per drive, posture and CG offset: the largest added mass (grid value, and the linear
    interpolation to the limiting criterion) with every margin ≥ 0 (``safety`` = 1) or every
    load ≤ limit / ``safety``. None when even the lightest mass fails; ``beyond_grid`` when the
    heaviest passes. ``key`` names the utilisation columns (e.g. the 95th percentiles);
    ``criteria`` which margins count (:data:`NECK`: the helmet-dependent ones)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["drive"], r["posture_deg"], r["dx_m"], r["dz_m"]), []).append(r)
    out = []
    for (drive, posture, dx, dz), g in groups.items():
        g = sorted(g, key=lambda r: r["dm_kg"])
        out.append({"drive": drive, "posture_deg": posture, "dx_m": dx, "dz_m": dz,
                    **limit_of(g, safety, key, criteria)})
    return out


# -- confidence ----------------------------------------------------------------------------
@dataclass(frozen=True)
class FitCovariance:
    """A fit's parameters (``effects.<name>.<param>``), values and covariance, SI."""

    names: tuple
    values: np.ndarray
    cov: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def overrides(self, x) -> dict:
        """{effect: {param: value}} for one parameter vector."""
        out: dict = {}
        for key, v in zip(self.names, x):
            _, eff, p = key.split(".")
            out.setdefault(eff, {})[p] = float(v)
        return out


def read_gaussian(doc: dict, spec: ModelSpec, source: str, keys, what: str):
    """(names, mean, covariance) of a JSON document's normal distribution over config
    parameters, ``keys`` = the document's (names, mean, covariance) fields: the shapes agree,
    the covariance is finite (returned symmetrised), every name is ``effects.<effect>.<param>``
    of an effect the config enables. Else one line naming the file and ``what`` writes one."""
    try:
        names = tuple(doc[keys[0]])
        mean = np.array(doc[keys[1]], float)
        cov = np.array(doc[keys[2]], float)
    except (KeyError, TypeError, ValueError):
        raise UserError(f"{source}: not {what}") from None
    k = len(names)
    if mean.shape != (k,) or cov.shape != (k, k) or not np.all(np.isfinite(cov)):
        raise UserError(f"{source}: {keys[1]}/{keys[2]} do not match {k} parameters")
    for key in names:
        parts = str(key).split(".")
        if len(parts) != 3 or parts[0] != "effects" or parts[1] not in spec.effects:
            raise UserError(f"{source}: {key} is not a parameter of an effect enabled in the "
                            "config")
    return names, mean, 0.5 * (cov + cov.T)


def load_fit(doc: dict, spec: ModelSpec, source: str = "fit") -> FitCovariance:
    """Validate a FIT.json document (``atb-neck fit --json-out``) against the config."""
    names, values, cov = read_gaussian(
        doc, spec, source, ("parameters", "values", "covariance"),
        "a fit file (needs parameters, values, covariance; write one with atb-neck fit "
        "--json-out)")
    bounds = [REGISTRY[key.split(".")[1]].param(key.split(".")[2]) for key in names]
    return FitCovariance(names, values, cov, np.array([p.lower for p in bounds]),
                         np.array([p.upper for p in bounds]))


def sample_params(mean, cov, lower, upper, n: int, seed: int = 0,
                  max_draws: int = 200) -> np.ndarray:
    """``n`` draws of N(mean, cov) inside [lower, upper] (rejection: a draw outside the
    physiological bounds is not a plausible subject), seeded. n×k array."""
    rng = np.random.default_rng(seed)
    mean, lower, upper = (np.asarray(a, float) for a in (mean, lower, upper))
    kept, drawn = [], 0
    while sum(len(b) for b in kept) < n:
        batch = rng.multivariate_normal(mean, cov, size=max(n, 64), method="eigh")
        drawn += len(batch)
        kept.append(batch[np.all((batch >= lower) & (batch <= upper), axis=1)])
        if drawn > max_draws * n and sum(len(b) for b in kept) < n:
            raise UserError("the fit's covariance puts almost every draw outside the "
                            "physiological bounds; no confidence can be given")
    return np.concatenate(kept)[:n]


def margin_quantiles(samples: np.ndarray, q: float = 0.05) -> np.ndarray:
    """The ``q`` quantile of each margin over the samples (axis 0), linear interpolation:
    the margin the subject keeps with probability 1 − q under the fit's uncertainty."""
    return np.quantile(np.asarray(samples, float), q, axis=0)


def confidence_row(rows: list, q: float = 0.05) -> dict:
    """One case's confidence from its rows over the fit samples: each margin's ``q``
    quantile and each utilisation's 1 − q quantile (the same event: margin < 0 ⇔ u > 1)."""
    m = margin_quantiles([[r[c] for c in MARGINS] for r in rows], q)
    u = margin_quantiles([[r[f"u_{c}"] for c in CRITERIA] for r in rows], 1.0 - q)
    out = {f"{c}_p{round(q * 100):02d}": float(v) for c, v in zip(MARGINS, m)}
    out.update({f"u_{c}_p{round((1 - q) * 100):02d}": float(v) for c, v in zip(CRITERIA, u)})
    out["n_samples"] = len(rows)
    return out
