"""The modelling loop made explicit: baseline → +effect → +effect … until diagnosis says none.

Each step diagnoses the current config, adds the best candidate at its fitted values when it is
significant (ΔBIC ≤ −10; its confidence is recorded), re-polishes jointly every effect the
ladder has added so far (the config's own values stay as given), and measures the error again.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .diagnosis import SIGNIFICANT, diagnose
from .fitting import polish
from .runs import run as run_config


def _rms(r):
    from .channels import channels
    out = {}
    for name, ch in channels(r).items():
        sel = (ch.t >= r.t_ref - 0.02) & (ch.t <= r.t_ref + 0.30)
        out[name] = float(np.sqrt(np.mean(ch.residual[sel] ** 2)))
    return out


def ladder(r0, max_steps: int = 5, progress=None):
    """Steps [{config, added, confidence, reason, rms, rms_over_noise}], baseline first."""
    progress = progress or (lambda m: None)
    cfg, cur = r0.cfg, r0
    steps = [{"config": cfg, "added": None, "confidence": None, "reason": "baseline",
              "rms": _rms(cur)}]
    for k in range(max_steps):
        progress(f"ladder step {k + 1}: diagnosing {', '.join(cfg.spec.effects)}")
        try:
            d = diagnose(cur, progress=lambda m: progress("  " + m))
        except Exception as e:  # noqa: BLE001 - "nothing left to test" ends the ladder
            steps[-1]["stop"] = str(e)
            break
        steps[-1]["noise"] = d["noise"]
        v = d["verdict"]
        best = d["candidates"][0]
        if v["missing_effect"] is None or best["delta_bic"] > SIGNIFICANT:
            steps[-1]["stop"] = f"verdict none: {v['reason']}"
            break
        f = d["_fits"][v["missing_effect"]]
        added = [st["added"] for st in steps[1:]] + [v["missing_effect"]]
        if len(added) > 1:                  # re-polish everything the ladder has added
            progress(f"  polishing {', '.join(added)} jointly")
            p = polish(d["_problem"], f.spec, added)
            f = p if p.rss < f.rss else f
        cfg = cfg.with_spec(f.spec)
        cur = run_config(cfg, r0.bag.path, r0.drive_topic)
        steps.append({"config": cfg, "added": v["missing_effect"],
                      "confidence": v["confidence"], "reason": v.get("reason", ""),
                      "rms": _rms(cur), "diagnosis": d})
    return steps
