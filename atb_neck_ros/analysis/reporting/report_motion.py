"""The report's side view: the predicted head and neck moving over the impact, beside the
measured targets, as inline SVG with a small inline script (time slider, play button; no
network fetch), the failure windows on its time axis, and a still frame at the predicted
head-z peak that needs no script (shown always, so it prints).

The figure is model/figure.py's (the model's own kinematics, frame ``seat`` seen from the
right: x forward to the right, z up). The measured targets (``/head/position`` mask,
``/chest/position`` chest) are translated by one offset so that the measured mask target sits
on the model's at the time reference (impact), as the mask-displacement channel is measured
from impact; a bag without them is said to have none.
"""

from __future__ import annotations

import html
import json

import numpy as np

from ...model import build, figure

STEP_MS = 2.0                    # between animation frames (ms of test time)
WINDOW_MS = (-50.0, 300.0)       # from the time reference: the impact and the rebound
W, H, PAD = 560, 460, 30         # px: drawing, margin
AXIS_H = 58                      # px: the time axis under it (ticks, then its label)

# what is drawn (drawing order): (kind, id, points, style); kinds: line (two points), dot
# (one point, radius px), ring (the head: radius in m), path (a point's history so far)
ELEMENTS = (
    ("path", "head_cg_path", ("head_cg",), "stroke:#f5774d;stroke-width:1;fill:none;"
                                           "stroke-dasharray:3 2"),
    ("path", "mask_path", ("mask",), "stroke:#f5774d;stroke-width:1;fill:none;opacity:.6"),
    ("path", "m_mask_path", ("m_mask",), "stroke:#4e98e2;stroke-width:1.5;fill:none"),
    ("line", "torso", ("below", "t1"), "stroke:#8c8c8c;stroke-width:10"),
    ("ring", "head", ("head_imu",), "fill:#f5774d;fill-opacity:.18;stroke:#f5774d"),
    ("line", "neck", ("joint", "oc"), "stroke:#f5774d;stroke-width:7"),
    ("line", "slip_travel", ("t1", "joint"), "stroke:#d81b1b;stroke-width:5"),
    ("dot", "t1", ("t1",), "fill:#8c8c8c"),
    ("dot", "oc", ("oc",), "fill:#c04f20"),
    ("dot", "head_cg", ("head_cg",), "fill:#c04f20"),
    ("dot", "helmet", ("helmet",), "fill:#333"),
    ("dot", "m_mask", ("m_mask",), "fill:#4e98e2;stroke:#1f5f9f"),
    ("dot", "m_chest", ("m_chest",), "fill:#4e98e2;stroke:#1f5f9f"),
    ("dot", "mask", ("mask",), "fill:#f5774d;stroke:#c04f20"),
)
RADIUS = {"t1": 5, "oc": 4, "head_cg": 4, "helmet": 5, "mask": 3, "m_mask": 6, "m_chest": 6}
LEGEND = (("#f5774d", "predicted (model)"), ("#d81b1b", "slip-joint travel (predicted)"),
          ("#4e98e2", "measured (photogrammetry targets)"))


def motion_frames(r) -> dict:
    """The side view's data: ``t_ms`` (frame times from the time reference), ``points``
    name -> N×2 (x, z) m in frame seat (NaN where a measured target has no sample), the
    registration ``offset`` (m) and which ``measured`` topics the bag has."""
    from ... import bagio
    res = r.result
    t_ms_all = (res.t - r.t_ref) * 1e3
    lo, hi = max(WINDOW_MS[0], t_ms_all[0]), min(WINDOW_MS[1], t_ms_all[-1])
    if hi < lo:              # a record that ends before the window (a truncated recording)
        lo, hi = t_ms_all[0], t_ms_all[-1]
    want = np.arange(lo, hi + 1e-9, STEP_MS)
    k = np.unique(np.clip(np.searchsorted(t_ms_all, want), 0, len(res.t) - 1))
    model = build(r.cfg.spec)
    pts = figure.model_points(model, res.data[k])
    out = {name: np.c_[x, z] for name, (x, z) in pts.items()}
    out["below"] = out["t1"] + (0.0, -0.25)
    bag = bagio.read_bag(r.bag.path, topics=set(figure.MEASURED_TOPICS.values()))
    present = {part: bag.series[topic] for part, topic in figure.MEASURED_TOPICS.items()
               if topic in bag.series and len(bag.series[topic]) > 1}
    offset = None
    if "mask" in present:
        s = present["mask"]
        at_ref = [np.interp(r.t_ref, s.t, s.values["point"][:, i]) for i in (0, 2)]
        ref = figure.model_points(model, res.data[int(np.clip(
            np.searchsorted(res.t, r.t_ref), 0, len(res.t) - 1))])["mask"]
        offset = figure.registration(at_ref, ref)
        for part, s in present.items():
            out[f"m_{part}"] = np.column_stack([np.interp(
                res.t[k], s.t, s.values["point"][:, i], left=np.nan, right=np.nan)
                for i in (0, 2)]) + offset
    return {"t_ms": t_ms_all[k], "points": out, "offset": offset,
            "measured": [figure.MEASURED_TOPICS[p] for p in sorted(present)] if offset
            else [], "peak_index": int(np.argmax(res.head_fz[k]))}


def _px(points):
    """(x, z) m -> SVG px (x right, z up), one scale for both axes; and that scale px/m."""
    allp = np.concatenate([p for p in points.values()])
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0) - figure.HEAD_RADIUS, allp.max(axis=0) + figure.HEAD_RADIUS
    scale = min((W - 2 * PAD) / (hi[0] - lo[0]), (H - 2 * PAD) / (hi[1] - lo[1]))

    def f(p):
        return np.c_[PAD + (p[:, 0] - lo[0]) * scale, H - PAD - (p[:, 1] - lo[1]) * scale]
    return {name: f(p) for name, p in points.items()}, scale


def _element(kind, eid, names, style, px, k, scale, ids):
    """One SVG element at frame ``k`` (the still frame, and the animation's first frame)."""
    ident = f" id='sv-{eid}'" if ids else ""
    p = [px[n][k] if n in px else None for n in names]
    if any(q is None for q in p):
        return ""
    hidden = "" if all(np.all(np.isfinite(q)) for q in p) else " visibility='hidden'"
    q = [np.nan_to_num(v) for v in p]
    if kind == "line":
        return (f"<line{ident} x1='{q[0][0]:.1f}' y1='{q[0][1]:.1f}' x2='{q[1][0]:.1f}' "
                f"y2='{q[1][1]:.1f}' style='{style};stroke-linecap:round'{hidden}/>")
    if kind in ("dot", "ring"):
        rad = figure.HEAD_RADIUS * scale if kind == "ring" else RADIUS[eid]
        return (f"<circle{ident} cx='{q[0][0]:.1f}' cy='{q[0][1]:.1f}' r='{rad:.1f}' "
                f"style='{style}'{hidden}/>")
    trail = px[names[0]][:k + 1]
    trail = trail[np.all(np.isfinite(trail), axis=1)]
    return (f"<polyline{ident} points='" + " ".join(f"{x:.1f},{y:.1f}" for x, y in trail)
            + f"' style='{style}'/>")


def _svg(px, scale, k, t_ms, ids, note):
    bar = 0.05 * scale                                   # a 5 cm scale bar
    parts = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{W}' height='{H}' "
             f"viewBox='0 0 {W} {H}' style='background:#fcfcfc;border:1px solid #ccc'>",
             f"<line x1='{PAD}' y1='{H - 12}' x2='{PAD + bar:.1f}' y2='{H - 12}' "
             f"style='stroke:#222;stroke-width:2'/><text x='{PAD + bar + 6:.1f}' "
             f"y='{H - 8}' font-size='11'>5 cm</text>",
             f"<text x='{W - 150}' y='{H - 8}' font-size='11'>x forward → (frame seat)</text>",
             f"<text x='8' y='16' font-size='11'>z up ↑</text>"]
    for i, (colour, label) in enumerate(LEGEND):
        if colour == "#4e98e2" and note:
            continue
        parts.append(f"<circle cx='{W - 215}' cy='{34 + 15 * i}' r='5' style='fill:{colour}'/>"
                     f"<text x='{W - 205}' y='{38 + 15 * i}' font-size='11'>{label}</text>")
    parts += [_element(kind, eid, names, style, px, k, scale, ids)
              for kind, eid, names, style in ELEMENTS]
    ident = " id='sv-time'" if ids else ""
    parts.append(f"<text{ident} x='{W - 190}' y='18' font-size='13' "
                 f"font-weight='bold'>t = {t_ms[k]:.0f} ms</text>")
    if note:
        parts.append(f"<text x='{PAD}' y='{H - 30}' font-size='12' fill='#9a6b00'>"
                     f"{html.escape(note)}</text>")
    return "".join(parts) + "</svg>"


def _time_axis(t_ms, windows, peak_ms, ref_label):
    t0, t1 = float(t_ms[0]), float(t_ms[-1])

    def x(t):
        return PAD + (t - t0) / (t1 - t0) * (W - 2 * PAD)
    parts = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{W}' height='{AXIS_H}' "
             f"viewBox='0 0 {W} {AXIS_H}'>",
             f"<line x1='{PAD}' y1='20' x2='{W - PAD}' y2='20' style='stroke:#444'/>"]
    for w in windows:
        a, b = max(w["t_start"], t0), min(w["t_end"], t1)
        if b > a:
            parts.append(f"<rect class='sv-window' x='{x(a):.1f}' y='8' width='{x(b) - x(a):.1f}'"
                         f" height='24' style='fill:#ff9800;opacity:.3'><title>failure window: "
                         f"{html.escape(w['channel'])} {w['t_start']:.0f}–{w['t_end']:.0f} ms"
                         f"</title></rect>")
    for tick in np.arange(np.ceil(t0 / 50) * 50, t1 + 1e-9, 50):
        parts.append(f"<line x1='{x(tick):.1f}' y1='17' x2='{x(tick):.1f}' y2='23' "
                     f"style='stroke:#444'/><text x='{x(tick):.1f}' y='36' font-size='10' "
                     f"text-anchor='middle'>{tick + 0.0:.0f}</text>")
    parts.append(f"<text x='{x(peak_ms):.1f}' y='7' font-size='10' text-anchor='middle'>"
                 f"peak</text><line id='sv-cursor' x1='{x(peak_ms):.1f}' y1='6' "
                 f"x2='{x(peak_ms):.1f}' y2='34' style='stroke:#d81b1b;stroke-width:2'/>")
    parts.append(f"<text x='{W - PAD}' y='{AXIS_H - 5}' font-size='10' text-anchor='end'>"
                 f"time from "
                 f"{html.escape(ref_label)} [ms]; shaded: failure windows</text></svg>")
    return "".join(parts), (t0, t1)


SCRIPT = """(function(){
const D = %s;
window.sideView = D;
const $ = (id) => document.getElementById(id);
const slider = $('sv-slider'), play = $('sv-play');
function pt(n, k){ const p = D.px[n]; if (!p) return null; const q = p[k];
  return (q === null || q[0] === null) ? null : q; }
function show(k){
  D.current = k;
  for (const [kind, id, names] of D.elements){
    const el = $('sv-' + id); if (!el) continue;
    const p = names.map((n) => pt(n, k));
    if (kind === 'path'){
      const out = [];
      for (let i = 0; i <= k; i++){ const q = pt(names[0], i); if (q) out.push(q[0] + ',' + q[1]); }
      el.setAttribute('points', out.join(' ')); continue; }
    if (p.some((q) => q === null)){ el.setAttribute('visibility', 'hidden'); continue; }
    el.setAttribute('visibility', 'visible');
    if (kind === 'line'){ el.setAttribute('x1', p[0][0]); el.setAttribute('y1', p[0][1]);
      el.setAttribute('x2', p[1][0]); el.setAttribute('y2', p[1][1]); }
    else { el.setAttribute('cx', p[0][0]); el.setAttribute('cy', p[0][1]); }
  }
  $('sv-time').textContent = 't = ' + D.t_ms[k].toFixed(0) + ' ms';
  const c = D.axis_x0 + (D.t_ms[k] - D.t0) / (D.t1 - D.t0) * D.axis_w;
  $('sv-cursor').setAttribute('x1', c); $('sv-cursor').setAttribute('x2', c);
  slider.value = k;
}
let timer = null;
function stop(){ clearInterval(timer); timer = null; play.textContent = '▶ play'; }
play.addEventListener('click', () => {
  if (timer){ stop(); return; }
  if (D.current >= D.t_ms.length - 1) show(0);
  play.textContent = '❚❚ pause';
  timer = setInterval(() => { if (D.current >= D.t_ms.length - 1){ stop(); return; }
    show(D.current + 1); }, D.frame_ms);
});
slider.addEventListener('input', () => { stop(); show(Number(slider.value)); });
D.show = show;
show(0);
})();"""


def side_view_html(r, cmp_) -> str:
    """The report section: animated side view, its controls and time axis, and the still
    frame at the predicted head-z peak."""
    if len(r.result.t) < 2:
        return ("<h2>Side view: predicted vs measured head and neck motion</h2><p>The record "
                "holds fewer than two samples: nothing to animate.</p>")
    f = motion_frames(r)
    px, scale = _px(f["points"])
    t_ms, k_peak = f["t_ms"], f["peak_index"]
    note = "" if f["measured"] else ("no measured positions in this bag (/head/position, "
                                     "/chest/position): predicted only")
    axis, (t0, t1) = _time_axis(t_ms, cmp_["failure_windows"], t_ms[k_peak], r.ref_label)
    data = {"t_ms": [round(float(t), 3) for t in t_ms], "peak_index": k_peak,
            "frame_ms": 40, "t0": t0, "t1": t1, "axis_x0": PAD, "axis_w": W - 2 * PAD,
            "elements": [[kind, eid, list(names)] for kind, eid, names, _ in ELEMENTS],
            "px": {n: [[None, None] if not np.all(np.isfinite(q)) else
                       [round(float(q[0]), 1), round(float(q[1]), 1)] for q in p]
                   for n, p in px.items()},
            "measured": f["measured"]}
    said = (f"Measured (blue): {', '.join(f['measured'])} — the mask and chest targets, "
            f"translated by ({f['offset'][0] * 1e3:.1f}, {f['offset'][1] * 1e3:.1f}) mm so that "
            f"the measured mask target sits on the model's at {html.escape(r.ref_label)} "
            f"(the mask-displacement channel is measured from there); blue line: its path."
            if f["measured"] else f"<b>{note}</b>: nothing measured to compare in space.")
    helmet = " Dark dot: the helmet's added mass (helmet_mass)." if "helmet" in px else ""
    return (
        "<h2>Side view: predicted vs measured head and neck motion</h2>"
        f"<p>Predicted (orange): the model's own kinematics — the torso top T1 (grey), the "
        f"C7–T1 slip-joint travel s (red, compression down), the neck to the occipital "
        f"condyle, the head (circle, radius {figure.HEAD_RADIUS * 100:.1f} cm drawn about its "
        f"own CG) with the head CG and its path (dashed) and the model's mask target.{helmet} "
        f"{said} Frame seat seen from the right (x forward, z up), one scale on both axes "
        f"(5 cm bar); every {STEP_MS:g} ms from {t_ms[0]:.0f} to {t_ms[-1]:.0f} ms from "
        f"{html.escape(r.ref_label)}.</p>"
        "<style>@media print{.side-view{display:none}}</style>"     # paper gets the still
        "<div class='side-view'>" + _svg(px, scale, 0, t_ms, True, note)
        + f"<div><button id='sv-play' type='button'>▶ play</button> <input id='sv-slider' "
        f"type='range' min='0' max='{len(t_ms) - 1}' value='0' style='width:{W - 90}px'>"
        f"</div>{axis}</div>"
        f"<script>{SCRIPT % json.dumps(data)}</script>"
        f"<h3 id='sv-still-title'>Still frame at the predicted head-z peak "
        f"({t_ms[k_peak]:.0f} ms from {html.escape(r.ref_label)})</h3><div id='sv-still'>"
        + _svg(px, scale, k_peak, t_ms, False, note) + "</div>")
