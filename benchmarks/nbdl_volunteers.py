"""The loop on seven real people (NBDL 15 G frontal sled tests, data/nbdl/): import, fit each
volunteer, the typical volunteer, and leave-one-subject-out, timed as a user waits for it.

    .venv/bin/python benchmarks/nbdl_volunteers.py [--write-typical config/nbdl_typical.yaml]

Prints, per volunteer and as medians, ISO/TS 18571 ratings (50–250 ms of the record) on the
four channels the records measure (analysis/evaluation/record_frame.py): the thesis's model (iii)
driven by the rotating T1, the shipped typical model, each volunteer's own fit, and the typical
model of the other six (one parameter set fitted to the six together) against the reference a model
must beat: the mean response of the other six.

The fit: bounded least squares (scipy) of the slip joint, both pitch joints (S1, V1, the stop
S2 beyond S5 and its unloading factor S4, the neutral angle θ0), the frontal-flexion effects
(chin_chest, flexion_hysteresis, extensor_reflex), the neck length (a factor on the C7–T1 →
OC and → neck CG vectors) and the head CG (= the head IMU point, which the records cannot
tell apart), on the four record-frame curves each divided by its measured peak; a
volunteer's own fit first without the flexion additions, then with all from there. The record-frame
curves are what these records measure; the package's own fit (atb-neck fit) whitens sensor-frame
channels by a noise floor that a model this far from the data never reaches.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atb_neck_ros import config  # noqa: E402
from atb_neck_ros.analysis.evaluation import record_frame  # noqa: E402
from atb_neck_ros.analysis.evaluation.iso18571 import iso18571  # noqa: E402
from atb_neck_ros.bagio import read_bag  # noqa: E402
from atb_neck_ros.model import ModelSpec, build, simulate  # noqa: E402
from atb_neck_ros.model.effects import REGISTRY  # noqa: E402
from atb_neck_ros.model.segments import L7  # noqa: E402

RECORDS = ROOT / "data" / "nbdl" / "15g"
MAP = ROOT / "config" / "import" / "nbdl.yaml"
TYPICAL = ROOT / "config" / "nbdl_typical.yaml"
THESIS_III = ROOT / "config" / "l7_slip.yaml"
NAMES = tuple(record_frame.CHANNELS)
# (effect or "segments", parameter, lower, upper): what each volunteer's fit moves
FITTED = (("neck_pitch", "S1", 0, 500), ("neck_pitch", "V1", 0, 20), ("neck_pitch", "S2", 0, 2e4),
          ("neck_pitch", "S5", 0.05, 1.0), ("neck_pitch", "theta0", -0.5, 0.5),
          ("head_pitch", "S1", 0, 500), ("head_pitch", "V1", 0, 20), ("head_pitch", "S2", 0, 2e4),
          ("head_pitch", "S5", 0.05, 1.0), ("head_pitch", "theta0", -0.5, 0.5),
          ("slip_joint", "k1", 1e3, 1e5), ("slip_joint", "c1", 0, 3000),
          # what frontal flexion needs beyond them (library bounds): the stops' unloading
          # factor S4 (held at GEBOD's 0.7 before), chin-chest contact, flexion hysteresis,
          # the extensors' reflex
          ("neck_pitch", "S4", 0, 1), ("head_pitch", "S4", 0, 1),
          ("chin_chest", "phi_c", 0.6, 1.6), ("chin_chest", "K_c", 0, 1e4),
          ("chin_chest", "C_c", 0, 100),
          ("flexion_hysteresis", "phi_h", 0.05, 1.5), ("flexion_hysteresis", "K_h", 0, 2e4),
          ("flexion_hysteresis", "r_u", 0, 1),
          ("extensor_reflex", "t_delay", 0.01, 0.15), ("extensor_reflex", "tau", 0.005, 0.1),
          ("extensor_reflex", "K_e", 0, 200), ("extensor_reflex", "C_e", 0, 10),
          ("segments", "neck_length", 0.7, 1.4), ("segments", "cg_x", -0.02, 0.06),
          ("segments", "cg_z", 0.0, 0.08))
# the fit's first stage moves these only (the frontal-flexion additions held where they
# exert nothing); the second stage moves all from there, so it never ends worse
FIRST = np.array([i for i in range(len(FITTED)) if not 12 <= i < 24])
# where each volunteer's own fit starts (not the shipped typical model, so that re-deriving it
# does not start from itself): L7's geometry, GEBOD's stops (S2, S5, S4 = 0.7) and damping V1
# with a soft spring S1 = 20 N·m/rad, the thesis's slip joint (k1 8756.34 N/m, c1 262.690
# N·s/m); contact, hysteresis and reflex absent (K_c = C_c = K_h = K_e = C_e = 0) at angles
# the heads reach (1.3 and 0.8 rad of flexion from T1) and a reflex delay inside the pulse
# (60 ms, τ 20 ms), so that their gradients are not zero there. The fit is not convex: from
# 1.0 and 0.6 rad the own fits' medians came out up to 0.02 lower on head z and rotation
START = np.array([20.0, 0.647362, 1854.54, 0.436332, 0.0, 20.0, 0.647362, 1854.54, 0.436332,
                  0.0, 8756.34, 262.690, 0.7, 0.7, 1.3, 0.0, 0.0, 0.8, 0.0, 0.5,
                  0.06, 0.02, 0.0, 0.0, 1.0, *L7.oc_to_head_cg])


class Record:
    """One imported volunteer: the drive (T1), the measured record-frame curves."""

    def __init__(self, name, bag_path, cfg):
        bag = read_bag(bag_path)
        d, m = bag.get(cfg.drive_topic), bag.get(cfg.measured_topic)
        self.name, self.t, self.f, self.w = name, d.t, d.values["lin"], cfg.pitch_rate(d)
        self.meas = record_frame.measured_curves(m)
        self.mt = m.t
        lo, hi = record_frame.WINDOW
        self.tt = self.t[0] + np.arange(lo, hi, 1.0 / record_frame.RATE)
        self.sel = (m.t >= self.t[0] + lo) & (m.t <= self.t[0] + hi)
        self.scale = {k: np.abs(v[self.sel]).max() for k, v in self.meas.items()}

    def predicted(self, spec):
        r = simulate(build(spec), self.t, self.f, pitch_rate=self.w)
        return record_frame.curves(r.t, r.head_fx, r.head_fz, r.head_pitch, r.head_rate)

    def ratings(self, curves, t=None) -> dict:
        t = self.t if t is None else t
        return {k: iso18571(np.interp(self.tt, self.mt, self.meas[k]),
                            np.interp(self.tt, t, curves[k]), dt=1.0 / record_frame.RATE)
                ["overall"] for k in NAMES}


def values_of(spec) -> np.ndarray:
    seg = spec.segments
    out = []
    for eff, p, _, _ in FITTED:
        if eff != "segments":
            out.append(spec.effects[eff][p])
    lam = seg.c7t1_to_oc[1] / L7.c7t1_to_oc[1]
    return np.array(out + [lam, *seg.oc_to_head_cg])


def fitted_base(spec) -> ModelSpec:
    """``spec`` with every effect FITTED moves, those it lacks at their typical values."""
    eff = {k: dict(v) for k, v in spec.effects.items()}
    for name in dict.fromkeys(f[0] for f in FITTED if f[0] != "segments"):
        eff.setdefault(name, REGISTRY[name].typical())
    return ModelSpec(eff, spec.onset_threshold, spec.max_step, spec.segments)


def spec_of(base, x) -> ModelSpec:
    eff = {k: dict(v) for k, v in base.effects.items()}
    for (name, p, _, _), v in zip(FITTED, x):
        if name != "segments":
            eff[name][p] = float(v)
    lam, cgx, cgz = (float(v) for v in x[-3:])
    seg = replace(base.segments, c7t1_to_oc=tuple(lam * v for v in L7.c7t1_to_oc),
                  c7t1_to_neck_cg=tuple(lam * v for v in L7.c7t1_to_neck_cg),
                  oc_to_head_cg=(cgx, cgz), oc_to_head_imu=(cgx, cgz))
    return ModelSpec(eff, base.onset_threshold, base.max_step, seg)


def residual(rec, spec) -> np.ndarray:
    """The four record-frame curves' misfit, each over its measured peak."""
    try:
        p = rec.predicted(spec)
    except Exception:                     # a parameter set the model refuses: far away
        return np.full(4 * rec.sel.sum(), 10.0)
    r = np.concatenate([(np.interp(rec.mt[rec.sel], rec.t, p[k]) - rec.meas[k][rec.sel])
                        / rec.scale[k] for k in NAMES])
    return np.where(np.isfinite(r), r, 10.0)


def fit(args) -> np.ndarray:
    """One parameter set for the records ``recs`` together (one record: its own fit), by
    bounded least squares from ``x0`` (None: ``base``'s values) over the parameters
    ``free`` (indices into FITTED; the rest held at ``x0``)."""
    recs, base, x0, nfev, *free = args
    lo, hi = np.array([f[2] for f in FITTED]), np.array([f[3] for f in FITTED])
    x0 = np.clip(values_of(base) if x0 is None else x0, lo, hi)
    idx = free[0] if free else np.arange(len(FITTED))

    def full(z):
        x = x0.copy()
        x[idx] = z
        return x
    z = least_squares(lambda z: np.concatenate([residual(r, spec_of(base, full(z)))
                                                for r in recs]),
                      x0[idx], bounds=(lo[idx], hi[idx]), x_scale=hi[idx] - lo[idx],
                      diff_step=1e-3, max_nfev=nfev).x
    return full(z)


def own_fit(args) -> np.ndarray:
    """A volunteer's own fit in two stages: FIRST from START, then every parameter."""
    rec, base = args
    return fit(([rec], base, fit(([rec], base, START, 600, FIRST)), 300))


def fit_all(tasks, how=fit) -> list:
    """``how`` (``fit``, ``own_fit``) of each task, on the machine's cores (each a process)."""
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=min(len(tasks), os.cpu_count() or 1)) as pool:
        return list(pool.map(how, tasks))


def table(title, rows):
    print(f"\n{title}")
    print(f"  {'record':8s}" + "".join(f"{n:>15s}" for n in NAMES))
    for name, r in rows:
        print(f"  {name:8s}" + "".join(f"{r[n]:15.3f}" for n in NAMES))
    med = {n: float(np.median([r[n] for _, r in rows])) for n in NAMES}
    print(f"  {'median':8s}" + "".join(f"{med[n]:15.3f}" for n in NAMES))
    return med


LABELS = {"head_ax_sled": "head x acceleration, sled axes [G]",
          "head_az_sled": "head z acceleration, sled axes [G]",
          "head_alpha": "head angular acceleration [rad/s²]",
          "head_rotation": "head rotation from the initial posture [deg]"}


def corridors_of(recs) -> dict | None:
    """The seven's ARCGen corridors per channel (analysis/cohort/corridors.py), or None (with a
    note) when the optional arcgen-python is not installed."""
    from concurrent.futures import ProcessPoolExecutor

    from atb_neck_ros import cache
    from atb_neck_ros.analysis.cohort import corridors
    from atb_neck_ros.errors import UserError
    try:
        with ProcessPoolExecutor(min(4, os.cpu_count() or 1)) as pool:   # one channel each
            return corridors.record_corridors([(r.mt - r.mt[0], r.meas) for r in recs],
                                              map_=pool.map, memo=cache.memo(
                                                  "corridors", corridors,
                                                  dists=corridors.DEPENDS))
    except UserError as e:
        print(f"note: no corridors in the figure: {e}", file=sys.stderr)
        return None


def figure(recs, models, path) -> None:
    """Four panels, one per channel: the seven measured (grey), their mean (black), their
    ARCGen ±1 SD corridor over the rated window (shaded) and each model driven by each
    volunteer's own T1 (coloured; one line per volunteer)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    preds = {label: [r.predicted(spec) for r in recs] for label, spec in models.items()}
    corr = corridors_of(recs)
    for ax, name in zip(axes.flat, NAMES):
        t_ms = (recs[0].mt - recs[0].mt[0]) * 1e3
        if corr:
            poly = corr[name].polygon()
            ax.fill(poly[:, 0] * 1e3, poly[:, 1], color="gold", alpha=0.45, lw=0,
                    label="their ARCGen corridor (±1 SD, 50–250 ms)")
        for k, r in enumerate(recs):
            ax.plot((r.mt - r.mt[0]) * 1e3, r.meas[name], color="0.6", lw=0.8,
                    label="the seven volunteers, measured" if k == 0 else None)
        mean = np.mean([np.interp(recs[0].mt, r.mt, r.meas[name]) for r in recs], axis=0)
        ax.plot(t_ms, mean, color="k", lw=2, label="their mean response")
        for (label, curves), colour in zip(preds.items(), ("tab:red", "tab:blue")):
            for k, (r, c) in enumerate(zip(recs, curves)):
                ax.plot((r.t - r.t[0]) * 1e3, c[name], color=colour, lw=0.8, alpha=0.7,
                        label=f"{label}, each driven by its own T1" if k == 0 else None)
        ax.axvspan(0, record_frame.WINDOW[0] * 1e3, color="0.93", zorder=0)
        ax.axvspan(record_frame.WINDOW[1] * 1e3, 300, color="0.93", zorder=0)
        ax.set_title(LABELS[name], fontsize=10)
        ax.set_xlim(0, 300)
    for ax in axes[1]:
        ax.set_xlabel("time from the record's zero [ms] (shaded: outside the rated window)")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("NBDL 15 G frontal sled tests, seven volunteers (NHTSA database values); "
                 "corridors: ARCGen (Hartlen & Cronin 2022)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figure", metavar="PNG", help="draw the seven (measured, the thesis "
                    "model, the typical model, each driven by the volunteer's own T1)")
    ap.add_argument("--write-typical", metavar="YAML", help="write one parameter set fitted "
                    "to the seven together as a params file (the shipped one: "
                    "config/nbdl_typical.yaml)")
    a = ap.parse_args(argv)
    tic = time.perf_counter()
    cfg = config.load(TYPICAL)
    tmp = Path(tempfile.mkdtemp(prefix="nbdl_"))
    recs = []
    exe = Path(sys.executable).with_name("atb-neck")
    for csv in sorted(RECORDS.glob("*.csv")):
        name = csv.stem.rsplit("_", 1)[-1]
        subprocess.run([str(exe), "import", str(csv), "--map", str(MAP), "-o",
                        str(tmp / name)], check=True, stdout=subprocess.DEVNULL)
        recs.append(Record(name, tmp / name, cfg))
    t_import = time.perf_counter() - tic
    base = fitted_base(cfg.spec)
    thesis = config.load(THESIS_III).spec
    thesis = ModelSpec(thesis.effects, thesis.onset_threshold, thesis.max_step, base.segments)
    table("thesis model (iii), T1 drive rotating", [(r.name, r.ratings(r.predicted(thesis)))
                                                   for r in recs])
    table("typical model (config/nbdl_typical.yaml)",
          [(r.name, r.ratings(r.predicted(cfg.spec))) for r in recs])
    tic_fit = time.perf_counter()
    xs = fit_all([(r, base) for r in recs], own_fit)
    t_fit = time.perf_counter() - tic_fit
    table("own fit (each volunteer alone)",
          [(r.name, r.ratings(r.predicted(spec_of(base, x)))) for r, x in zip(recs, xs)])
    folds = [[j for j in range(len(recs)) if j != i] for i in range(len(recs))]
    tic_loso = time.perf_counter()
    typicals = fit_all([([recs[j] for j in others], base,
                         np.median([xs[j] for j in others], axis=0), 200) for others in folds])
    t_loso = time.perf_counter() - tic_loso
    loso, mean_ref = [], []
    for r, others, xt in zip(recs, folds, typicals):
        loso.append((r.name, r.ratings(r.predicted(spec_of(base, xt)))))
        mean = {k: np.mean([np.interp(r.mt, recs[j].mt, recs[j].meas[k]) for j in others],
                           axis=0) for k in NAMES}
        mean_ref.append((r.name, r.ratings(mean, r.mt)))
    table("leave one out: the typical model of the other six", loso)
    table("reference: the mean response of the other six", mean_ref)
    if a.figure:
        figure(recs, {"thesis model (iii)": thesis, "typical model": cfg.spec}, a.figure)
    if a.write_typical:
        spec = spec_of(base, fit((recs, base, np.median(xs, axis=0), 200)))
        config.dump(cfg.with_spec(spec), a.write_typical,
                    header="the typical NBDL volunteer: one fit to the seven together "
                           "(benchmarks/nbdl_volunteers.py)")
    total = time.perf_counter() - tic
    print(f"\nimport seven {t_import:.1f} s, fit seven {t_fit:.1f} s, seven leave-one-out "
          f"fits {t_loso:.1f} s, whole walk-through {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
