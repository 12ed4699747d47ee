"""The modelling loop made explicit: baseline → +effect → +effect … until diagnosis says none.

Each step diagnoses the current config, adds the best candidate at its fitted values when it is
significant (ΔBIC ≤ −10; its confidence is recorded) and measures the error again. From step 2
on, every candidate is fitted jointly with the effects the ladder has already added (each was
first fitted while the others were still missing); the config's own values stay as given.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .channels import channels
from .diagnosis import SIGNIFICANT, diagnose
from .fitting import WINDOW
from .runs import run as run_config


def _rms(r):
    """Per-channel RMS residual (SI) over the window the fits score."""
    out = {}
    for name, ch in channels(r).items():
        sel = (ch.t >= r.t_ref + WINDOW[0]) & (ch.t <= r.t_ref + WINDOW[1])
        out[name] = float(np.sqrt(np.mean(ch.residual[sel] ** 2)))
    return out


def over_floor(steps) -> None:
    """Add to each step ``rms_over_floor`` (per scored channel: RMS error over the fit window
    in units of its residual noise floor, SPEC §8.1 — the quantity the fits minimise, 1 =
    consistent with the noise) and ``combined_over_floor`` (all those channels together,
    sample-weighted). Each step uses the floor of its own diagnosis (the last one known when
    the ladder stopped before diagnosing it)."""
    floors = {}
    for st in steps:
        floors = st.get("residual_noise") or floors
        per = {k: st["rms"][k] / sd for k, sd in floors.items() if k in st["rms"]}
        st["rms_over_floor"] = per
        st["combined_over_floor"] = (float(np.sqrt(np.mean([v * v for v in per.values()])))
                                     if per else float("nan"))


def ladder(r0, max_steps: int = 5, progress=None, first=None):
    """Steps [{config, added, confidence, reason, rms (per channel, SI), total_rms_over_noise
    (all scored channels, noise-whitened: what the fits minimise), noise, residual_noise,
    rms_over_floor, combined_over_floor (see `over_floor`)}], baseline first.
    ``first``: a diagnosis of ``r0`` already made (the report's), reused for step 1."""
    progress = progress or (lambda m: None)
    cfg, cur = r0.cfg, r0
    steps = [{"config": cfg, "added": None, "confidence": None, "reason": "baseline",
              "rms": _rms(cur)}]
    for k in range(max_steps):
        progress(f"ladder step {k + 1}: diagnosing {', '.join(cfg.spec.effects)}")
        try:
            added = [st["added"] for st in steps[1:]]
            d = first if (k == 0 and first is not None) else \
                diagnose(cur, progress=lambda m: progress("  " + m), refit=added)
        except UserError as e:               # "nothing left to test" ends the ladder
            steps[-1]["stop"] = str(e)
            break
        steps[-1]["noise"] = d["noise"]
        steps[-1]["residual_noise"] = d.get("residual_noise", {})
        if len(steps) == 1:
            steps[0]["total_rms_over_noise"] = d["baseline_rms_over_noise"]
        v = d["verdict"]
        best = d["candidates"][0]
        if v["missing_effect"] is None or best["delta_bic"] > SIGNIFICANT:
            steps[-1]["stop"] = f"verdict none: {v['reason']}"
            break
        f = d["_fits"][v["missing_effect"]]      # fitted jointly with the earlier additions
        cfg = cfg.with_spec(f.spec)
        cur = run_config(cfg, r0.bag.path, r0.drive_topic)
        steps.append({"config": cfg, "added": v["missing_effect"],
                      "confidence": v["confidence"], "reason": v.get("reason", ""),
                      "rms": _rms(cur), "total_rms_over_noise": f.rms, "diagnosis": d})
    over_floor(steps)
    return steps
