"""A SYNTHETIC nine-subject cohort on the thesis's 10 G drop (``atb-neck make-bags --cohort``).

The thesis's Night Vision Goggle study had nine subjects (§5.1: at the 10 G drop their chest
peaks spanned 11.20-15.20 G and their head peaks 14.69-19.48 G, gravity removed) and varied
the helmet's added mass and CG (0/1.36/2.73 kg × 0/2.54/5.08 cm). Those records are not
public; this module makes a stand-in, labelled synthetic wherever the L7 bag is labelled a
reconstruction:

1. anthropometry spread over the 5th-95th percentile of male aircrew: stature and body mass
   stratified (one draw per ninth of the 5-95 % band, shuffled) from normals with the 1967
   USAF flying-personnel survey's moments as commonly quoted (stature 177.3 ± 6.2 cm, mass
   78.7 ± 9.7 kg; **unverified**: the survey report was not available here). The measured
   head is L7's (Table 5.1) scaled geometrically: bare head mass by λ_L³, helmet + mask
   (3.63 lb, thesis §5.2) unchanged, CG and OC by λ_L, the inertia tensor by m·λ_L²;
2. each subject's own slip joint (k1, k2, c1) and seat-to-torso coupling (ω, ζ) drawn from
   the log-normal :data:`POPULATION` (a stated synthetic distribution, not a measured one);
   the other effects of the L7 truth (active muscle, head pitch, quadratic damping) at L7's
   calibrated values;
3. the records: each subject on L7's reconstructed 10 G drop with each helmet of
   :data:`HELMETS`, sensor noise on every channel as the L7 bag (``synth.bags``);
4. a subject is redrawn (seeded) until every one of its records peaks inside the published
   envelopes with a margin for the noise (:data:`MARGIN_G`); the sidecar says how many were.

Writes ``DIR/subjects.yaml`` (the manifest: a subjects file, usable by every command that
takes one), ``DIR/bags/<record>/`` and ``DIR/truth.yaml`` (the true distribution and values:
TEST-ONLY, nothing outside test/ reads it).
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import yaml

from ..model import G, ModelSpec
from ..model import subjects as subjmod
from ..model.segments import IN, LB
from . import l7

SYNTHETIC_NOTE = ("SYNTHETIC: a generated subject of a synthetic cohort (atb-neck make-bags "
                  "--cohort); not a recording of a person")
N_SUBJECTS = 9
CHEST_ENVELOPE_G = (11.20, 15.20)      # thesis §5.1, nine subjects, gravity removed
HEAD_ENVELOPE_G = (14.69, 19.48)       # thesis §5.1
MARGIN_G = 0.15                        # > the 0.02 G sensor noise's largest excursion
STATURE_M = (1.773, 0.062)             # mean, SD: USAF 1967 (unverified, see above)
MASS_KG = (78.7, 9.7)                  # mean, SD: USAF 1967 (unverified, see above)
PERCENTILES = (0.05, 0.95)
HELMET_MASK_KG = 3.63 * LB             # thesis §5.2: 13.06 lb head segment − 9.43 lb head
# Table 5.1 / App. A, anatomical coordinates (m, kg·m²): what the cohort's heads scale
L7_HEAD = {
    "cg": (-0.1351 * IN, 0.0634 * IN, 0.9115 * IN),
    "oc": (-1.04 * IN, 0.0, -1.22 * IN),
    "tensor": np.array([[144.07, -2.9, 9.73], [-2.9, 149.09, 1.2], [9.73, 1.2, 120.1]])
    * LB * IN * IN,
}
# parameter key -> (median, coefficient of variation): log-normal, independent (synthetic)
POPULATION = {
    "effects.slip_joint.k1": (8756.34, 0.20),          # N/m, median = thesis model (iii)
    "effects.slip_hardening.k2": (689476.0, 0.30),     # N/m², median = thesis model (iii)
    "effects.slip_joint.c1": (262.690, 0.20),          # N·s/m, median = thesis model (iii)
    "effects.seat_coupling.omega": (65.0, 0.20),       # rad/s
    "effects.seat_coupling.zeta": (0.30, 0.20),        # 1
}
UNITS = {"k1": "N/m", "k2": "N/m²", "c1": "N·s/m", "omega": "rad/s", "zeta": "1"}
# (name tag, helmet_mass dm kg, dx m, dz m): three cells of the study's factorial, CG forward
HELMETS = (("h0", 0.0, 0.0, 0.0), ("h136_254", 1.36, IN, 0.0),
           ("h273_508", 2.73, 2 * IN, 0.0))


def _normal_ppf(p):
    from scipy.stats import norm
    return float(norm.ppf(p))


def anthropometry(rng) -> list:
    """Nine (height m, mass kg) pairs, one per ninth of the 5-95 % band on each axis."""
    lo, hi = PERCENTILES
    out = []
    for (mu, sd) in (STATURE_M, MASS_KG):
        p = lo + (hi - lo) * (np.arange(N_SUBJECTS) + rng.uniform(size=N_SUBJECTS)) / N_SUBJECTS
        rng.shuffle(p)
        out.append([mu + sd * _normal_ppf(q) for q in p])
    return list(zip(*out))


def head_of(height_m: float) -> dict:
    """The subject's measured head (subjects-file fields): L7's scaled by stature."""
    lam = height_m / subjmod.L7_HEIGHT_M
    bare = (13.06 * LB - HELMET_MASK_KG) * lam ** 3
    m = bare + HELMET_MASK_KG
    tensor = L7_HEAD["tensor"] * (m / (13.06 * LB)) * lam ** 2
    return {"head_mass_kg": round(m, 6),
            "head_cg_m": [round(v * lam, 7) for v in L7_HEAD["cg"]],
            "oc_m": [round(v * lam, 7) for v in L7_HEAD["oc"]],
            "head_inertia_tensor_kg_m2": [[round(float(v), 9) for v in row] for row in tensor]}


def draw_parameters(rng) -> dict:
    out = {}
    for key, (median, cv) in POPULATION.items():
        s = math.sqrt(math.log(1.0 + cv * cv))
        out[key] = float(median * math.exp(s * rng.standard_normal()))
    return out


def truth_spec(values: dict, seg) -> ModelSpec:
    """L7's truth model with the subject's own slip joint, seat coupling and segments."""
    base = l7.truth_spec(l7.CALIBRATED)
    eff = {k: dict(v) for k, v in base.effects.items()}
    for key, v in values.items():
        _, name, param = key.split(".")
        eff[name][param] = v
    return ModelSpec(eff, base.onset_threshold, base.max_step, seg)


def peaks(r) -> tuple:
    """(chest, head) z peaks in G, gravity removed (the published numbers' convention)."""
    return float(r.torso_fz.max() / G - 1.0), float(r.head_fz.max() / G - 1.0)


def _inside(chest, head):
    return (CHEST_ENVELOPE_G[0] + MARGIN_G <= chest <= CHEST_ENVELOPE_G[1] - MARGIN_G and
            HEAD_ENVELOPE_G[0] + MARGIN_G <= head <= HEAD_ENVELOPE_G[1] - MARGIN_G)


def make_cohort(out_dir, seed: int = 21, progress=None) -> Path:
    """Write the synthetic cohort (module docstring) to ``out_dir``; returns subjects.yaml."""
    from .bags import l7_lateral, write_drop
    progress = progress or (lambda m: None)
    out_dir = Path(out_dir)
    bags = out_dir / "bags"
    if bags.exists():
        shutil.rmtree(bags)
    bags.mkdir(parents=True)
    rng = np.random.default_rng(seed)
    subjects, records, truth, redrawn = [], [], {}, 0
    for k, (height, mass) in enumerate(anthropometry(rng)):
        sid = f"C{k + 1:02d}"
        doc = {"id": sid, "height_m": round(height, 4), "mass_kg": round(mass, 2),
               **head_of(height)}
        subject = subjmod.subject_from(doc, f"cohort subject {sid}")
        while True:             # redraw the coefficients until every record is inside
            values = draw_parameters(rng)
            runs = []
            for tag, dm, dx, dz in HELMETS:
                rec = subjmod.Record(f"{sid}_{tag}", bags / f"{sid}_{tag}", sid,
                                     {"dm": dm, "dx": dx, "dz": dz})
                spec = truth_spec(values, subjmod.record_segments(subject, rec))
                runs.append((rec, l7.truth(l7.CALIBRATED, spec=spec)))
            pk = [peaks(run[2]) for _, run in runs]
            if all(_inside(*p) for p in pk):
                break
            redrawn += 1
        progress(f"subject {sid} ({k + 1}/{N_SUBJECTS}): {height:.3f} m, {mass:.1f} kg, "
                 f"head peaks {', '.join(f'{p[1]:.2f}' for p in pk)} G")
        subjects.append(doc)
        truth[sid] = {"parameters": values, "records": {}}
        noise = np.random.default_rng([seed, k])
        for (rec, (t, f, r, chest_disp, mask_disp)), (chest, head) in zip(runs, pk):
            custom = {"provenance": SYNTHETIC_NOTE,
                      "test_time_zero_ns": str(int(round(l7.T_IMPACT * 1e9))),
                      "subject": f"{sid} (synthetic cohort, seed {seed})",
                      "helmet": f"dm {rec.helmet['dm']:g} kg, dx {rec.helmet['dx']:g} m, "
                                f"dz {rec.helmet['dz']:g} m (known, added to the head)",
                      "generator": f"atb-neck make-bags --cohort (atb_neck_ros.synth.cohort), "
                                   f"seed {seed}"}
            write_drop(rec.bag, noise, t, f, r, chest_disp, mask_disp, l7_lateral(t), custom)
            records.append({"bag": f"bags/{rec.name}", "subject": sid, "helmet": rec.helmet})
            truth[sid]["records"][rec.name] = {"chest_peak_G": chest, "head_peak_G": head}
    manifest = out_dir / "subjects.yaml"
    manifest.write_text(
        f"# {SYNTHETIC_NOTE}.\n# Nine synthetic subjects on the L7 reconstruction's 10 G drop, "
        f"seed {seed}; see atb_neck_ros/synth/cohort.py for how they were made.\n"
        + yaml.safe_dump({"provenance": SYNTHETIC_NOTE, "subjects": subjects,
                          "records": records}, sort_keys=False, width=100, default_flow_style=None))
    (out_dir / "truth.yaml").write_text(
        "# TEST-ONLY truth of the synthetic cohort. Nothing outside test/ may read this.\n"
        + yaml.safe_dump({
            "provenance": SYNTHETIC_NOTE, "seed": seed,
            "population": {k: {"distribution": "lognormal", "median": m, "cv": cv,
                               "unit": UNITS[k.rsplit(".", 1)[1]]}
                           for k, (m, cv) in POPULATION.items()},
            "fixed_effects": "active_muscle, head_pitch, slip_quadratic_damping at L7's "
                             "calibrated values (synth/l7.py)",
            "anthropometry": {"stature_m": {"mean": STATURE_M[0], "sd": STATURE_M[1]},
                              "mass_kg": {"mean": MASS_KG[0], "sd": MASS_KG[1]},
                              "sampling": "stratified over the 5-95 % band, shuffled"},
            "acceptance": {"chest_envelope_G": list(CHEST_ENVELOPE_G),
                           "head_envelope_G": list(HEAD_ENVELOPE_G), "margin_G": MARGIN_G,
                           "subjects_redrawn": redrawn},
            "subjects": truth}, sort_keys=False, width=100, default_flow_style=None))
    return manifest
