"""Profile-likelihood uncertainties of fitted parameters, at the record's noise scale.

The sandwich σ of `diagnosis.robust` is a linearisation: it reads the likelihood's curvature
at the optimum. Where the likelihood is not quadratic over ±1σ it misleads — the active
muscle's delay and time constant trade off along a curved valley, and with a drive σ twice the
head's a held-out record's optimum lay 7.6 sandwich σ from the truth in τ while the truth's RSS
was only 21 above the optimum's (README "Known gaps"). The profile interval follows the valley:
for parameter i, Δ(v) = min over the others of RSS(pᵢ = v) − RSS_min, and its 1-σ half-width
is where Δ reaches κᵢ.

κᵢ is the noise scale of that parameter: for a quadratic RSS with white unit-variance noise
Δ(p̂ᵢ ± δ) = δ²/Aᵢᵢ (A = (JᵀJ)⁻¹, the profile's curvature), so Δ = 1 at δ = √Aᵢᵢ, the
white σ; with the record's correlated noise the sandwich gives Var pᵢ = (ABA)ᵢᵢ, so the
threshold that reproduces it is κᵢ = (ABA)ᵢᵢ / Aᵢᵢ (the likelihood-ratio interval scaled as in
Rotnitzky & Jewell 1990). For a quadratic likelihood the profile σ equals the sandwich σ; where
the valley bends or flattens it is wider. The reported σ is the larger of the two sides' and of
the sandwich's.
"""

from __future__ import annotations

import numpy as np

from .fitting import fit, spec_at, unit_coordinates


def _profile(problem, f, i, z_i, start=None):
    """(min RSS, spec) with parameter i fixed at normalised value z_i, the others refitted
    from ``start`` (a spec; the optimum's when None) — the same refit budget at every point,
    warm-started from the neighbouring point outwards so each follows the valley."""
    free = [p for j, p in enumerate(f.free) if j != i]
    z = unit_coordinates(start, f.free) if start is not None else np.array(f.z, float)
    z[i] = z_i
    spec = spec_at(f.spec, f.free, z)
    r = problem.residual(spec)
    if not free:
        return float(r @ r), spec
    g = fit(problem, spec, free, starts=1, probes=0, max_nfev=10 * (len(free) + 1),
            coarse=False)
    return (g.rss, g.spec) if g.rss < float(r @ r) else (float(r @ r), spec)


def profile_sigma(problem, f, cov_z, names=None) -> dict:
    """{"effect.param": 1-σ (SI)} by profile likelihood for the parameters of ``f`` (of the
    effects ``names`` when given). ``cov_z``: the sandwich covariance in the fit's normalised
    coordinates (`diagnosis.robust`).

    The profile is evaluated at ±1, ±2, ±3 sandwich σ s₀ (inside the range, each point's
    refit starting from the one inside it); the interval is
    {v : Δ(v) ≤ κ} with Δ taken from the lowest profile value found (the RSS surface of a
    delay is rough at the sample scale, so the optimum found may be a neighbour's), its edges
    interpolated in √Δ (exact for a quadratic valley) and extrapolated the same way beyond 3 s₀.
    The reported σ is the larger distance from the fitted value to an edge, never below s₀."""
    J = f.jac
    if J is None or cov_z is None:
        return {}
    A = np.linalg.pinv(J.T @ J)
    out = {}
    for i, (name, p) in enumerate(f.free):
        if names is not None and name not in names:
            continue
        s0 = float(np.sqrt(max(cov_z[i, i], 0.0)))
        kappa = float(cov_z[i, i] / A[i, i]) if A[i, i] > 0 else 0.0
        if not (s0 > 0 and kappa > 0):
            continue
        z0 = float(f.z[i])
        pts = {0: _profile(problem, f, i, z0)[0]}
        for side in (-1, 1):
            start = None
            for m in (1, 2, 3):
                if 0.0 <= z0 + side * m * s0 <= 1.0:
                    pts[side * m], start = _profile(problem, f, i, z0 + side * m * s0, start)
        low = min(pts.values())
        half = [s0]
        for side in (-1, 1):
            room = z0 if side < 0 else 1.0 - z0
            ms = [0] + [m for m in (1, 2, 3) if side * m in pts]
            root = [np.sqrt(max(pts[side * m] - low, 0.0)) for m in ms]
            edge = None
            for (m0, r0), (m1, r1) in zip(zip(ms, root), zip(ms[1:], root[1:])):
                if r1 * r1 > kappa:
                    edge = (m0 + (np.sqrt(kappa) - r0) / (r1 - r0) * (m1 - m0)
                            if r1 > r0 else m1) * s0
                    break
            if edge is None:            # still inside at the last point: extrapolate
                m1, r1 = ms[-1], root[-1]
                edge = room if r1 <= 0 else min(m1 * s0 * np.sqrt(kappa) / r1, room)
            half.append(edge)
        out[f"{name}.{p.name}"] = float(max(half) * (p.upper - p.lower))
    return out
