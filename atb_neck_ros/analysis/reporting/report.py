"""`atb-neck report`: one self-contained HTML file (plots embedded as PNG data URIs)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from ...model import G
from ..evaluation.channels import channels, display
from ..evaluation.compare import compare
from ..evaluation.filters import DEFAULT_CFC, cfc_filter
from ..identification.diagnosis import diagnose, verdict_words
from .figure_html import png_img
from .report_motion import side_view_html
from .report_record_frame import record_frame_html
from .wording import explained_words

CSS = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 8px;"
       "color:#222}table{border-collapse:collapse;max-width:100%}td,th{border:1px solid #ccc;"
       "padding:3px 8px;text-align:right}th{background:#eee}"
       # cells wrap between words only; a table too wide for the window scrolls by itself
       "table{display:block;overflow-x:auto}"
       ".note{background:#fff3cd;padding:8px;border:1px solid #e0c060}"
       ".legend{font-size:90%;color:#444}img{max-width:100%;height:auto}"
       "pre{background:#f6f6f6;padding:6px;font-size:12px;white-space:pre-wrap}")
METRICS_LEGEND = (
    "<p class='legend'>RMS: of the residual (predicted − measured); Δpeak: predicted − "
    "measured peak, and Δt peak the time between them (no peak: the prediction is 0 "
    "throughout); Sprague &amp; Geers M, P, C: magnitude, phase and comprehensive error (0 = "
    "identical); ISO/TS 18571: Z corridor, E<sub>P</sub> phase, E<sub>M</sub> magnitude, "
    "E<sub>S</sub> slope scores and R their weighted rating (each 0..1, 1 = identical; rating "
    "excellent R &gt; 0.94, good &gt; 0.80, fair &gt; 0.58, else poor). G: " f"{G} m/s².</p>")
DIAGNOSIS_LEGEND = (
    "<p class='legend'>ΔBIC: change of the Bayesian information criterion when the effect is "
    "added to the config as given (≤ −10: significant, lower is better; bars are clipped at "
    f"±{{clip:g}}, the value is printed); explained: share of the config's residual energy the "
    "fit removes; × floor: the residual's RMS in units of its noise floor (1 = what a correct "
    "model leaves). Nij: neck injury criterion (FMVSS 208); DRI: dynamic response index "
    "(seat, limit 18).</p>")
RANK_CLIP = 100.0            # ΔBIC bars beyond ± this are clipped (the value is printed)


def _filter_label(cfc):
    return f"SAE J211 CFC {cfc:g}" if cfc else "unfiltered"


def channel_curves(r, cfc=DEFAULT_CFC) -> dict:
    """What the channel plots draw, in display units (G, deg/s, in): per channel ``t_ms``
    (from the time reference), ``measured``, ``predicted`` and ``residual`` after SAE J211
    CFC ``cfc`` (the curves the metrics score), and ``measured_raw`` (drawn lighter)."""
    out = {}
    for name, ch in channels(r).items():
        m, unit = display(name, cfc_filter(ch.measured, ch.t, cfc))
        out[name] = {"unit": unit, "t_ms": (ch.t - r.t_ref) * 1e3, "measured": m,
                     "predicted": display(name, cfc_filter(ch.predicted, ch.t, cfc))[0],
                     "residual": display(name, cfc_filter(ch.residual, ch.t, cfc))[0],
                     "measured_raw": display(name, ch.measured)[0]}
    return out


def channel_figure(name, c, windows, ref_label, cfc=DEFAULT_CFC):
    """One channel: raw measured (light), filtered measured and predicted; filtered residual
    below; failure windows shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(10, 4.6), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.3]})
    f = _filter_label(cfc)
    t_ms, u = c["t_ms"], c["unit"]
    ax.plot(t_ms, c["measured_raw"], lw=1.6, color="#5b8fd9", alpha=0.6, zorder=1,  # a halo
            label="measured, raw")                              # behind the filtered one
    ax.plot(t_ms, c["measured"], lw=0.9, color="k", label=f"measured ({f})")
    ax.plot(t_ms, c["predicted"], lw=1.2, color="C3", label=f"predicted ({f})")
    ax2.plot(t_ms, c["residual"], lw=0.8, color="C0", label=f"residual ({f})")
    for w in windows:
        if w["channel"] == name:
            for a_ in (ax, ax2):
                a_.axvspan(w["t_start"], w["t_end"], color="C1", alpha=0.15, lw=0)
    ax.set_ylabel(f"{name} [{u}]")
    ax2.set_ylabel(f"residual [{u}]")
    ax2.set_xlabel(f"time from {ref_label} [ms]")
    ax.set_xlim(-150, 400)
    ax.legend(loc="upper right")
    ax.set_title(f"{name}: measured vs predicted, {f} (shaded: failure windows)")
    return fig


def _plot_channels(r, cmp_):
    cfc = cmp_["filter"]["sae_j211_cfc"]
    return [png_img(channel_figure(name, c, cmp_["failure_windows"], r.ref_label, cfc))
            for name, c in channel_curves(r, cfc).items()]


def _plot_injury(r):
    import matplotlib.pyplot as plt
    inj, res = r.injury, r.result
    tol = inj["tolerance"]
    t_ms = (r.t - r.t_ref) * 1e3
    fig, axs = plt.subplots(3, 1, figsize=(10, 6.5), sharex=True)
    axs[0].plot(t_ms, inj["nij"], color="C3")
    axs[0].axhline(tol.nij_limit, ls="--", color="k", lw=0.8)
    axs[0].set_ylabel("Nij [1]")
    axs[1].plot(t_ms, res.neck_fz, color="C0")
    axs[1].axhline(tol.tension_limit, ls="--", color="k", lw=0.8)
    axs[1].axhline(-tol.compression_limit, ls="--", color="k", lw=0.8)
    axs[1].set_ylabel("upper-neck Fz [N]\n(+ tension)")
    axs[2].plot(t_ms, res.neck_my, color="C2")
    axs[2].axhline(tol.flexion_limit, ls="--", color="k", lw=0.8)
    axs[2].axhline(-tol.extension_limit, ls="--", color="k", lw=0.8)
    axs[2].set_ylabel("upper-neck My [N·m]\n(+ flexion)")
    axs[2].set_xlabel(f"time from {r.ref_label} [ms]")
    axs[0].set_title(f"injury: {tol.title} (dashed: limits)")
    axs[0].set_xlim(-150, 400)
    return png_img(fig)


def _plot_ranking(d):
    return png_img(ranking_figure(d)) if d["candidates"] else ""


def ranking_figure(d):
    """ΔBIC per candidate on a linear scale around the significance line (−10), clipped at
    ±RANK_CLIP with the value printed: a +5896 and a −2267 stay readable side by side."""
    import matplotlib.pyplot as plt
    from ..identification.diagnosis import SIGNIFICANT
    c = d["candidates"][::-1]
    fig, ax = plt.subplots(figsize=(8, 0.4 * len(c) + 1.2))
    vals = [x["delta_bic"] for x in c]
    shown = np.clip(vals, -RANK_CLIP, RANK_CLIP)
    ax.barh([x["effect"] for x in c], shown,
            color=["C0" if v <= SIGNIFICANT else "0.7" for v in vals])
    for k, (v, s) in enumerate(zip(vals, shown)):
        ax.text(s, k, f" {v:+.1f} " + ("(clipped)" if v != s else ""), va="center",
                ha="left" if s >= 0 else "right", fontsize=8)
    ax.axvline(SIGNIFICANT, ls="--", color="k", lw=0.8)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlim(-1.6 * RANK_CLIP, 1.6 * RANK_CLIP)        # room for the printed values
    # the dashed line is named above the plot, not by a tick: −10 and 0 are 4 px apart
    ax.set_xticks([-RANK_CLIP, -RANK_CLIP / 2, 0, RANK_CLIP / 2, RANK_CLIP])
    line = f"{SIGNIFICANT:g}".replace("-", "\u2212")         # the minus of the tick labels
    ax.text(SIGNIFICANT, 1.0, line, transform=ax.get_xaxis_transform(), ha="center",
            va="bottom", fontsize=8)
    ax.set_xlabel(f"ΔBIC against the config as given [1]; dashed: {line}, significant at "
                  "or left of it (blue bars)")
    ax.set_title(f"diagnosis: {verdict_words(d['verdict'])}", pad=14)   # the −10 above
    return fig


def _candidates_table(d) -> str:
    rows = ["<table><tr><th>candidate effect</th><th>ΔBIC [1]</th><th>explained</th>"
            "<th>residual [× floor]</th><th>on a bound</th></tr>"]
    for c in d["candidates"]:
        rows.append(f"<tr><td>{html.escape(c['effect'])}</td><td>{c['delta_bic']:+.1f}</td>"
                    f"<td>{html.escape(explained_words(c['explained_fraction']))}</td>"
                    f"<td>{c['residual_rms_over_noise']:.2f}</td>"
                    f"<td>{html.escape(', '.join(c['on_bound']) or 'no')}</td></tr>")
    return "".join(rows) + "</table>"


def _config_lines(cfg) -> str:
    """The enabled effects' values of a config, rounded (4 significant digits) with units."""
    from ...model.effects import REGISTRY
    out = []
    for name, params in cfg.spec.effects.items():
        eff = REGISTRY[name]
        out.append(f"{name}: " + ", ".join(
            f"{p.name} {params[p.name]:.4g}" + ("" if p.unit in ("", "1") else f" {p.unit}")
            for p in eff.params if p.name in params))
    return "\n".join(out)


def _plot_signature(d):
    """The residual left after the best chain (docs/design.md §7.3), per signature channel: its time
    history beside its amplitude spectrum, with both views' frequencies marked."""
    import matplotlib.pyplot as plt
    from ...model import build, simulate
    problem, sig = d.problem, d["residual_signature"]
    if not sig:
        return ""
    res = simulate(build(d.chain_spec), problem.t, problem.f, pitch_rate=problem.w)
    t_on = res.t_on if res.t_on is not None else problem.t_ref
    chans = {c[0]: c for c in problem.chans}
    imgs = []
    for e in sig:
        name, tm, meas, _ = chans[e["channel"]]
        resid, u = display(name, meas - np.interp(tm, problem.t, getattr(res, name)))
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 3.2),
                                      gridspec_kw={"width_ratios": [1.6, 1]})
        t_ms = (tm - t_on) * 1e3
        ax.plot(t_ms, resid, lw=0.8, color="C0")
        ax.axvspan(e["t_start_ms"], e["t_end_ms"], color="C1", alpha=0.15, lw=0)
        ax.set_xlabel("time from onset [ms]")
        ax.set_ylabel(f"measured − predicted [{u}]")
        ax.set_title(f"{name}: residual after the best chain (shaded: signature window)")
        dt = float(np.median(np.diff(tm)))
        amp = np.abs(np.fft.rfft((resid - resid.mean()) * np.hanning(len(resid))))
        amp *= 2.0 / np.hanning(len(resid)).sum()
        freq = np.fft.rfftfreq(len(resid), dt)
        keep = freq <= 0.45 / dt
        ax2.plot(freq[keep], amp[keep], color="C0", lw=1)
        for view, ls in (("transfer", "-"), ("residual", "--")):
            v = e["views"][view]
            if v:
                ax2.axvline(v["frequency_hz"], color="C3", ls=ls, lw=1,
                            label=f"{view} view {v['frequency_hz']:.1f} Hz, ζ "
                                  f"{v['damping_ratio']:.2f}")
        ax2.set_xscale("log")
        ax2.set_xlabel("frequency [Hz]")
        ax2.set_ylabel(f"amplitude [{u}]")
        ax2.set_title("residual spectrum (Hann)")
        if any(e["views"].values()):
            ax2.legend(fontsize=8)
        imgs.append(png_img(fig) + f"<p>{html.escape(e['hint'])} (hint rests on: "
                    f"{e['hint_rests_on'] or 'neither view'})</p>")
    return "<h3>What the unexplained residual looks like</h3>" + "".join(imgs)


def _plot_ladder(steps):
    """Each scored channel's error in units of its noise floor (what the fits minimise) and
    the combined figure, step by step; the floor (1) is the line to reach."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.8))
    labels = ["baseline"] + [f"+{s['added']}" for s in steps[1:]]
    x = range(len(steps))
    names = list(steps[0].get("rms_over_floor", {}))
    for k, name in enumerate(names):
        ax.plot(x, [s["rms_over_floor"].get(name, np.nan) for s in steps], "o-", lw=1,
                color=f"C{k}", label=name)
    ax.plot(x, [s.get("combined_over_floor", np.nan) for s in steps], "s-", lw=2.5,
            color="k", label="all channels")
    ax.axhline(1.0, ls="--", color="k", lw=0.8, label="noise floor")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_xticks(list(x), labels, rotation=15)
    ax.set_ylabel("RMS error / noise floor [–]")
    ax.set_title("the error ladder (residual RMS in units of each channel's noise floor)")
    return png_img(fig)


def _table(cmp_):
    rows = ["<tr><th>channel</th><th>RMS</th><th>peak meas.</th><th>peak pred.</th>"
            "<th>Δpeak %</th><th>Δt peak [ms]</th><th>S&amp;G M</th><th>S&amp;G P</th>"
            "<th>S&amp;G C</th><th>ISO Z</th><th>ISO E<sub>P</sub></th><th>ISO E<sub>M</sub>"
            "</th><th>ISO E<sub>S</sub></th><th>ISO R</th><th>rating</th></tr>"]
    for name, m in cmp_["channels"].items():
        rms, u = display(name, m["rms"])
        pm, _ = display(name, m["peak_measured"])
        pp, _ = display(name, m["peak_predicted"])
        sg, iso = m["sprague_geers"], m["iso18571"]
        f = (lambda v: "n/a" if v is None else f"{v:.3f}")
        dt = m["peak_time_error_ms"]
        rows.append(f"<tr><td>{name}</td><td>{rms:.3f} {u}</td><td>{pm:.3f} {u}</td>"
                    f"<td>{pp:.3f} {u}</td><td>{f(m['peak_error_pct'])}</td>"
                    f"<td>{'no peak' if dt is None else f'{dt:.1f}'}</td><td>{f(sg['M'])}</td>"
                    f"<td>{f(sg['P'])}</td><td>{f(sg['C'])}</td><td>{iso['corridor']:.3f}</td>"
                    f"<td>{iso['phase']:.3f}</td><td>{iso['magnitude']:.3f}</td>"
                    f"<td>{iso['slope']:.3f}</td><td>{iso['overall']:.3f}</td>"
                    f"<td>{iso['rating']}</td></tr>")
    return "<table>" + "".join(rows) + "</table>" + METRICS_LEGEND


def field_criteria_html(s: dict) -> str:
    """Brinkley DR/β and the injury risks of a summary (analysis.evaluation.runs.field_criteria),
    with the sources and what is unverified (injury/tolerances.yaml)."""
    parts = []
    b = s.get("brinkley")
    if b is not None:
        dr = ", ".join(f"DR<sub>{a}</sub> {v:+.2f} at {b['t_dr_ms'][a]:.0f} ms"
                       for a, v in b["dr"].items())
        beta = ", ".join(f"{lv} {v:.3f}" for lv, v in b["beta"].items())
        parts.append(
            f"<p>Brinkley dynamic response (from {html.escape(str(b['channel']))}, "
            f"{html.escape(b['input'])}; +x eyeballs in, +z eyeballs down): {dr}; β [1] at "
            f"the low / moderate / high risk limits: {beta} (β ≤ 1 within the level). "
            "Sources: Brinkley &amp; Shaffer 1971, NASA-STD-3001 Vol. 2"
            + (f"; <b>unverified</b> here: {len(b['unverified'])} of the model's numbers "
               f"({html.escape(', '.join(b['unverified'][:6]))}{', ...' if len(b['unverified']) > 6 else ''})"
               if b["unverified"] else "") + ".</p>")
    rows = "".join(
        f"<tr><td>{html.escape(v['title'])}</td><td>{v['peak']:.3f}</td>"
        f"<td>{v['probability'] * 100:.2f} %</td><td>{html.escape(v['source'])}</td>"
        f"<td>{'yes' if v['verified'] else 'no'}</td></tr>" for v in s.get("risk", {}).values())
    if rows:
        parts.append("<p>Probability of injury from the peak value (logistic risk "
                     "functions):</p><table><tr><th>risk function</th><th>peak [1]</th>"
                     "<th>P(injury)</th><th>source</th><th>verified</th></tr>" + rows +
                     "</table><p>The DRI has no risk function here: only single points were "
                     "found (DRI 18 ≈ 5 %, ejection; 17.7 ≈ 10 %, STANAG 4569).</p>")
    return "".join(parts)


def write_report(r, out, ladder: bool = False, progress=None, facts=None,
                 corridors=None) -> Path:
    """Write the HTML report of run ``r`` to ``out``; ``facts`` (a dict, if given) receives
    what it concluded: the verdict, the metrics' headline and any unmeasured axes;
    ``corridors`` {channel: Corridor}: a group's response corridors in the record-frame
    section (analysis/cohort/corridors.py)."""
    from ..evaluation.runs import summary
    progress = progress or (lambda m: None)
    cmp_ = compare(r)
    s = summary(r)
    parts = [f"<html><head><meta charset='utf-8'><title>atb_neck report</title>"
             f"<style>{CSS}</style></head><body><h1>Head/neck model vs test</h1>",
             f"<p>bag <code>{html.escape(str(r.bag.path))}</code>, config "
             f"<code>{html.escape(r.cfg.source)}</code>, drive <code>{r.drive_topic}</code>; "
             f"time from {r.ref_label}; curves {_filter_label(cmp_['filter']['sae_j211_cfc'])} "
             f"(raw measured samples drawn lighter).</p>"]
    if r.reconstruction:
        parts.append(f"<p class='note'>This bag is {html.escape(r.reconstruction)}.</p>")
    for g in cmp_.get("unmeasured", []):
        parts.append(f"<p class='note'>Not in the record: {html.escape(g['words'])} "
                     f"(<code>{html.escape(g['axis'])}</code>): {html.escape(g['why'])}.</p>")
    parts.append("<h2>Metrics</h2>" + _table(cmp_))
    if cmp_["out_of_scope"]:
        parts.append("<p>Out of model scope (not failures): " + "; ".join(
            f"{k}: {html.escape(v)}" for k, v in cmp_["out_of_scope"].items()) + "</p>")
    if cmp_.get("record_frame"):
        parts.append(record_frame_html(r, cmp_["record_frame"], corridors, facts))
    parts.append("<h2>Channels</h2>" + "".join(_plot_channels(r, cmp_)))
    parts.append(side_view_html(r, cmp_))              # animated side view (report_motion.py)
    inj = s["injury"]
    parts.append(f"<h2>Injury</h2><p>peak Nij {inj['nij_peak']:.3f} ({inj['nij_mode']}) at "
                 f"{inj['nij_t_ms']:.1f} ms; "
                 + (f"DRI {inj['dri']:.2f} (from {inj['dri_channel']})" if inj["dri"] is not None
                    else "DRI not computed (no seat IMU)") + "; minimum margins: axial "
                 f"{inj['min_margin_axial_N']['value']:.0f} N at "
                 f"{inj['min_margin_axial_N']['t_ms']:.0f} ms, moment "
                 f"{inj['min_margin_moment_Nm']['value']:.1f} N·m at "
                 f"{inj['min_margin_moment_Nm']['t_ms']:.0f} ms, 1 − Nij "
                 f"{inj['min_margin_nij']['value']:.3f}.</p>" + _plot_injury(r)
                 + field_criteria_html(s))
    progress("diagnosing (fits every candidate effect)")
    d = diagnose(r, progress=lambda m: progress("  " + m))
    v = d["verdict"]
    if facts is not None:
        facts.update(verdict=v, candidates=[{k: c[k] for k in ("effect", "delta_bic",
                                                                 "explained_fraction")}
                                            for c in d["candidates"]],
                     unmeasured=d.get("unmeasured", []),
                     iso18571={k: m["iso18571"]["overall"] for k, m in cmp_["channels"].items()})
    parts.append(f"<h2>Diagnosis</h2><p>verdict: <b>{html.escape(verdict_words(v))}</b>: "
                 f"{html.escape(v.get('reason', ''))}</p>"
                 + _plot_ranking(d) + _candidates_table(d)
                 + DIAGNOSIS_LEGEND.format(clip=RANK_CLIP) + _plot_signature(d))
    if ladder:
        parts += _ladder_html(r, d, progress)
    parts.append("</body></html>")
    Path(out).write_text("".join(parts))
    return Path(out)


def _ladder_html(r, first, progress) -> list:
    """The report's ladder section: the steps' errors over the floor, the chains tried and
    each step's config (analysis/identification/ladder.py), from the diagnosis already made
    (``first``)."""
    from ..identification.ladder import ladder as run_ladder, step_lines
    parts = []
    steps = run_ladder(r, progress=progress, first=first)
    names = list(steps[0].get("rms_over_floor", {}))
    parts.append("<h2>Ladder</h2>" + _plot_ladder(steps) + "<table><tr><th>step</th>"
                 "<th>added</th><th>confidence</th><th>head-z RMS [G]</th>"
                 + "".join(f"<th>{n} [× floor]</th>" for n in names)
                 + "<th>all [× floor]</th></tr>")
    for k, st in enumerate(steps):
        parts.append(f"<tr><td>{k}</td><td>{st['added'] or 'baseline'}</td>"
                     f"<td>{st['confidence'] or ''}</td>"
                     f"<td>{st['rms']['head_fz'] / G:.4f}</td>"
                     + "".join(f"<td>{_ratio(st['rms_over_floor'].get(n))}</td>"
                               for n in names)
                     + f"<td>{_ratio(st['combined_over_floor'])}</td></tr>")
    parts.append("</table>")
    parts.append(f"<p>the ladder ended: {html.escape(steps[-1].get('stop', ''))}</p>")
    chains = steps[0].get("chains", [])
    if len(chains) > 1:
        parts.append("<p>chains tried (BIC on the first step's record, the lowest kept):"
                     "</p><ul>" + "".join(
                         f"<li>{html.escape(' → '.join(c['effects']) or 'nothing')}: BIC "
                         f"{c['bic']:.1f}, {c['combined_over_floor']:.2f}× floor"
                         f"{' (kept)' if c['chosen'] else ''}</li>" for c in chains)
                     + "</ul>")
    for k, st in enumerate(steps):
        fitted = "".join(f"<p>{html.escape(ln)}</p>" for ln in step_lines(st)) if k else ""
        parts.append(f"<h3>step {k} config</h3>{fitted}<pre>"
                     + html.escape(_config_lines(st["config"])) + "</pre>")
    return parts


def _plot_passes(rows):
    """Each channel's error in units of its noise floor, and the combined figure, per pass."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 3.5))
    x = [r["pass"] for r in rows]
    for name in sorted({n for r in rows for n in r["rms_over_noise"]}):
        ax.plot(x, [r["rms_over_noise"].get(name, np.nan) for r in rows], "o-", lw=0.8,
                label=name)
    ax.plot(x, [np.nan if r["combined_over_noise"] is None else r["combined_over_noise"]
                for r in rows], "s-", color="k", lw=1.5,
            label="combined")
    ax.axhline(1.0, ls="--", color="k", lw=0.8, label="noise floor")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xlabel("pass [1]")
    ax.set_ylabel("RMS error / noise σ [1]")
    ax.set_title("error per pass, in units of each channel's noise floor")
    ax.legend(fontsize=8)
    return png_img(fig)


def _ratio(v) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.2f}"


def write_recording_report(passes, out, source, progress=None) -> Path:
    """Report of a recording from its own predicted/* topics, one section per pass (no config,
    so no diagnosis). Channel plots for the first complete pass of each model."""
    from ..recordings.recording import scores
    from ..evaluation.runs import summary
    rows = scores(passes, progress=progress)
    scored = [r for r in rows if r["compare"] is not None]
    ref = rows[0]["time_reference"]
    parts = [f"<html><head><meta charset='utf-8'><title>atb_neck recording report</title>"
             f"<style>{CSS}</style></head><body><h1>Recorded model vs test, pass by pass</h1>",
             f"<p>recording <code>{html.escape(str(source))}</code>: the model's own "
             f"predictions (<code>predicted/*</code>) against the measured head, split into "
             f"passes where the node reset (bag looped) or its parameters changed; time from "
             f"{ref}; curves SAE J211 CFC 60; window 0–300 ms. No config was given, so there "
             f"is no diagnosis (<code>atb-neck report REC --config CFG</code> re-simulates and "
             f"diagnoses).</p>"]
    prov = passes[0].run.reconstruction
    if prov:
        parts.append(f"<p class='note'>This recording is of a bag {html.escape(prov)}.</p>")
    names = sorted({n for r in rows for n in r["rms_over_noise"]} |
                   {n for r in scored for n in r["compare"]["channels"]})
    head = "".join(f"<th>{n} RMS (CFC 60)</th>" for n in names) + "".join(
        f"<th>{n} / noise</th>" for n in names)
    table = [f"<table><tr><th>pass</th><th>began</th><th>samples</th>{head}<th>combined / "
             f"noise</th><th>effects in force</th><th>complete</th></tr>"]
    for r in rows:
        chs = (r["compare"] or {}).get("channels", {})
        cells = "".join("<td>{:.4f} {}</td>".format(*display(n, chs[n]["rms"])) if n in chs
                        else "<td>–</td>" for n in names)
        cells += "".join(f"<td>{_ratio(r['rms_over_noise'].get(n))}</td>" for n in names)
        table.append(f"<tr><td>{r['pass']}</td><td>{html.escape(r['began'])}</td>"
                     f"<td>{r['samples']}</td>{cells}<td>{_ratio(r['combined_over_noise'])}</td>"
                     f"<td>{html.escape(passes[r['pass'] - 1].label)}</td>"
                     f"<td>{'yes' if r['complete'] else 'partial'}</td></tr>")
    figured = [r for r in rows if r["combined_over_noise"] is not None]
    parts.append("<h2>Passes</h2>" + "".join(table) + "</table>"
                 + (_plot_passes(figured) if figured else ""))
    plotted = set()
    for p, r in zip(passes, rows):
        over = ", ".join(f"{n} {v:.2f}" for n, v in r["rms_over_noise"].items())
        parts.append(f"<h2>Pass {p.index}: {html.escape(p.label)}</h2><p>began: "
                     f"{html.escape(p.began)}; {r['samples']} samples"
                     + (f", {r['dropped']} drive samples dropped by the node" if r["dropped"]
                        else "")
                     + (f"; <b>incomplete: {html.escape(p.missing)}</b>" if p.missing else
                        "" if p.complete else "; partial (no quiet segment before onset or "
                        "the window not covered)") + "; error / noise [1]: "
                     + (over or "no noise floor (no quiet segment)")
                     + (f"; filtered metrics not scored: {html.escape(r['unscored'])}"
                        if r["unscored"] else "") + ".</p>")
        if r["compare"] is None:
            continue
        parts.append(_table(r["compare"]))
        inj = summary(p.run)["injury"]
        parts.append(f"<p>peak Nij {inj['nij_peak']:.3f} ({inj['nij_mode']}) at "
                     f"{inj['nij_t_ms']:.1f} ms; minimum margins: axial "
                     f"{inj['min_margin_axial_N']['value']:.0f} N, moment "
                     f"{inj['min_margin_moment_Nm']['value']:.1f} N·m"
                     + (f"; DRI {inj['dri']:.2f}" if inj["dri"] is not None else "") + ".</p>")
        if p.complete and p.model not in plotted:
            plotted.add(p.model)
            parts.append("".join(_plot_channels(p.run, r["compare"])))
    parts.append("</body></html>")
    Path(out).write_text("".join(parts))
    return Path(out)
