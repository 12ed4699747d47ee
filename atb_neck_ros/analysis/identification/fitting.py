"""Fitting model parameters to measured head channels (bounded least squares with restarts).

The residual is every scored channel (head_fz, head_fx, head_rate when a gyro is present)
over the fit window, each divided by its residual noise floor σ (the residual of the config in
the quiet pre-impact segment, docs/design.md §7.2; see `noise_floors`), so channels in different units
weigh by their information. Parameters move in
[0, 1]-normalised coordinates inside the physiological bounds of docs/design.md §4.2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ...errors import UserError
from ...model import ModelSpec, build, simulate
from ...model.effects import REGISTRY
from ..evaluation.channels import (channels, floor_of, noise_sigma, quiet_samples, quiet_segment,
                                   residual_floor)
from ...topics import HEAD_IMU

FIT_CHANNELS = ("head_fz", "head_fx", "head_rate")
WINDOW = (-0.02, 0.30)          # s around the time reference scored by the fit
MIN_SAMPLES = 50                # scored samples a fit needs (≫ the ≤ 10 parameters fitted)
PENALTY = 1e3                   # whitened residual for a parameter set the model rejects


@dataclass
class Problem:
    """Everything a fit needs, picklable (workers get a copy)."""

    t: np.ndarray                 # drive stamps used (s)
    f: np.ndarray                 # drive specific force N×3
    chans: list                   # (name, t, measured, sigma, idx-into-t) per channel
    t_ref: float
    n: int = 0
    noise: dict = field(default_factory=dict)      # measured-channel noise σ (SI)
    floors: dict = field(default_factory=dict)     # name -> NoiseFloor: the σ that whitens
    drive_noise: tuple = (0.0, 0.0, 0.0)           # drive sensor σ per axis (SI, quiet segment)
    drive_noise_dof: float = 0.0                   # samples behind that σ, less one
    quiet: "Problem | None" = None                 # the quiet segment, unwhitened (σ = 1)
    baseline_rss: float = float("inf")     # set by the diagnosis for the current base model
    w: "np.ndarray | None" = None                  # drive pitch rate (rad/s), None: no rotation

    def residual(self, spec: ModelSpec) -> np.ndarray:
        try:
            r = simulate(build(spec), self.t, self.f, pitch_rate=self.w)
        except (UserError, ValueError, ZeroDivisionError, OverflowError, FloatingPointError):
            return np.full(self.n, PENALTY)
        out = []
        for name, tm, meas, sigma in self.chans:
            pred = np.interp(tm, self.t, getattr(r, name))
            out.append((pred - meas) / sigma)
        res = np.concatenate(out)
        return np.where(np.isfinite(res), res, PENALTY)

    def coarse(self, every: int = 3) -> "Problem":
        """The same problem on every ``every``-th drive and measured sample: the search runs
        here (the same model code, RK4 at twice the step), the final refinement on self."""
        chans = [(n, tm[::every], m[::every], s) for n, tm, m, s in self.chans]
        return Problem(self.t[::every], self.f[::every], chans, self.t_ref,
                       sum(len(c[1]) for c in chans), self.noise, self.floors,
                       self.drive_noise, w=None if self.w is None else self.w[::every])


def noise_floors(run, chs) -> tuple:
    """(measured σ, residual NoiseFloor) per fitted channel of ``run`` (its config's model),
    the drive sensor's σ per axis (about the mean, same quiet segment) and its dof.

    The fits whiten by the residual floor, not by the measured channel's noise: the fits
    minimise Σ (residual/σ)², and least squares weighs channels correctly (and BIC's
    n·ln(RSS/n) treats the whitened samples as exchangeable) only when σ is the noise the
    residual itself carries under a correct model. With the measured σ, a slip model's head x
    (whose residual also carries the drive's x noise) would weigh 1 + σ_drive²/σ_head² times
    its information, and its whitened residual would never reach 1. The floor is that of the
    config as given; candidates and greedy chains keep it, so their RSS stay comparable."""
    t0, t1 = quiet_segment(run)
    noise, floors = {}, {}
    for name in FIT_CHANNELS:
        if name in chs:
            noise[name] = noise_sigma(chs[name], run.t_ref, run.result.t_on)
            floors[name] = residual_floor(chs[name], t0, t1)
    quiet = run.drive[(run.t >= t0) & (run.t <= t1)]
    drive = tuple(float(v) for v in quiet.std(axis=0, ddof=1)) if len(quiet) > 20 else (0.0,) * 3
    return noise, floors, drive, max(len(quiet) - 1, 0)


def floors_for(problem: Problem, spec: ModelSpec) -> dict:
    """The residual noise floor of every fitted channel under ``spec`` (a candidate or a
    chain): the drive noise a model carries depends on the model (a pitch joint passes the
    drive's x noise into the pitch rate), so "consistent with the noise" is judged against the
    floor of the model being judged. Falls back to the config's floors."""
    q = problem.quiet
    if q is None:
        return dict(problem.floors)
    r = q.residual(spec)
    out, i = {}, 0
    for name, tm, _, _ in q.chans:
        out[name] = floor_of(r[i:i + len(tm)])
        i += len(tm)
    return out


def _quiet_problem(run, chs, names) -> Problem:
    t0, t1 = quiet_segment(run)
    chans = []
    for name in names:
        ch = chs[name]
        sel = quiet_samples(ch.t, t0, t1)
        chans.append((name, ch.t[sel], ch.measured[sel], 1.0))
    t_end = max(c[1][-1] for c in chans) + 0.005
    keep = run.t <= t_end
    return Problem(run.t[keep], run.drive[keep], chans, run.t_ref,
                   sum(len(c[1]) for c in chans),
                   w=None if run.drive_rate is None else run.drive_rate[keep])


def make_problem(run, window=WINDOW, topic=HEAD_IMU) -> Problem:
    chs = channels(run, topic)
    t_end = run.t_ref + window[1]
    keep = run.t <= t_end + 0.005
    noise, floors, drive, drive_dof = noise_floors(run, chs)
    chans = []
    for name in floors:
        ch = chs[name]
        sel = (ch.t >= run.t_ref + window[0]) & (ch.t <= t_end)
        chans.append((name, ch.t[sel], ch.measured[sel], floors[name].sigma))
    n = sum(len(c[1]) for c in chans)
    if n < MIN_SAMPLES:      # e.g. a recording cut before the impact: nothing to fit against
        raise UserError(f"{run.bag.path}: {n} measured head samples in the fit window "
                        f"({window[0] * 1e3:+.0f} to {window[1] * 1e3:+.0f} ms from "
                        f"{run.ref_label}); a fit needs at least {MIN_SAMPLES}")
    return Problem(run.t[keep], run.drive[keep], chans, run.t_ref, n, noise, floors, drive,
                   drive_dof, _quiet_problem(run, chs, list(floors)),
                   w=None if run.drive_rate is None else run.drive_rate[keep])


def free_params(spec: ModelSpec, extra=()) -> list:
    """(effect, Param) pairs to fit: the fitted parameters of every enabled effect."""
    out = []
    for name in REGISTRY:
        if name in spec.effects or name in extra:
            out += [(name, p) for p in REGISTRY[name].fitted()]
    return out


def refit_free(spec: ModelSpec, refit=()) -> list:
    """(effect, Param) pairs named by ``refit``: an effect name stands for all its fitted
    parameters (what the ladder and the greedy search pass for the effects they added), a key
    ``effects.<name>.<param>`` (or ``<name>.<param>``) for one parameter of the starting
    config (the ``refit`` key, ``--refit``). Each effect must be in ``spec``."""
    out = []
    for item in refit:
        parts = item.split(".")
        if parts[0] == "effects":
            parts = parts[1:]
        name = parts[0]
        if name not in spec.effects:
            raise UserError(f"refit: {item}: the effect {name} is not enabled in the config "
                            f"(enabled: {', '.join(spec.effects)})")
        params = REGISTRY[name].fitted() if len(parts) == 1 else \
            [p for p in REGISTRY[name].fitted() if p.name == parts[1]]
        out += [(name, p) for p in params if (name, p) not in out]
    return out


def jacobian(problem: Problem, spec: ModelSpec, free: list, h: float = 1e-4):
    """(residual, J) of ``problem`` under ``spec`` with respect to the [0, 1] coordinates of
    ``free``, by forward differences of step h (the fits' own ``diff_step``; backward at the
    upper bound)."""
    z0 = unit_coordinates(spec, free)
    r0 = problem.residual(spec_at(spec, free, z0))
    J = np.empty((len(r0), len(free)))
    for i in range(len(free)):
        step = h if z0[i] + h <= 1.0 else -h
        z = z0.copy()
        z[i] += step
        J[:, i] = (problem.residual(spec_at(spec, free, z)) - r0) / step
    return r0, J


def spec_at(spec, free, z):
    """``spec`` with the free parameters set from their unit coordinates ``z`` (0 = lower
    bound, 1 = upper)."""
    eff = {k: dict(v) for k, v in spec.effects.items()}
    for (name, p), zi in zip(free, z):
        eff.setdefault(name, REGISTRY[name].typical())[p.name] = p.lower + zi * (p.upper - p.lower)
    return ModelSpec(eff, spec.onset_threshold, spec.max_step, spec.segments)


def unit_coordinates(spec, free):
    """The free parameters of ``spec`` as unit coordinates in their bounds (clipped to 0..1)."""
    z = []
    for name, p in free:
        v = spec.effects.get(name, REGISTRY[name].typical())[p.name]
        z.append((v - p.lower) / (p.upper - p.lower))
    return np.clip(np.array(z, float), 0.0, 1.0)


@dataclass
class Fit:
    spec: ModelSpec
    free: list
    z: np.ndarray
    rss: float                    # whitened residual sum of squares
    n: int
    jac: np.ndarray | None
    success: bool
    message: str = ""
    idle: tuple = ()              # parameters the prediction does not depend on at all

    @property
    def k(self):
        return len(self.free)

    @property
    def bic(self) -> float:
        return bic(self.rss, self.n, self.k)

    @property
    def rms(self) -> float:
        return float(np.sqrt(self.rss / self.n))

    def on_bound(self, effects=None, tol=2e-3) -> list:
        """Names of fitted parameters (of ``effects`` if given) pushed against a bound of their
        physiological range. A coefficient resting on a lower bound of 0 is that sub-term being
        absent (e.g. no Coulomb friction, V2 = 0 in GEBOD), not a fit against a limit."""
        out = []
        idle = set(self.undetermined())
        for (name, p), zi in zip(self.free, self.z):
            if effects is not None and name not in effects:
                continue
            key = f"effects.{name}.{p.name}"
            if key not in idle and (zi > 1 - tol or (zi < tol and p.lower != 0.0)):
                out.append(key)
        return out

    def undetermined(self) -> list:
        """Fitted parameters the record cannot determine (`mark_undetermined`)."""
        return list(self.idle)

    def covariance(self) -> np.ndarray | None:
        """Parameter covariance (SI, in the order of ``free``) from the Jacobian:
        cov = s²(JᵀJ)⁻¹ with s² = RSS/(n − k), mapped from the [0, 1] fit coordinates."""
        if self.jac is None or self.n <= self.k:
            return None
        J = self.jac
        try:
            cov = np.linalg.pinv(J.T @ J) * (self.rss / (self.n - self.k))
        except np.linalg.LinAlgError:
            return None
        span = np.array([p.upper - p.lower for _, p in self.free])
        return cov * np.outer(span, span)

    def uncertainty(self) -> dict:
        """1-σ parameter uncertainties (SI) from :meth:`covariance`."""
        cov = self.covariance()
        if cov is None:
            return {}
        return {f"{name}.{p.name}": float(np.sqrt(max(cov[i, i], 0.0)))
                for i, (name, p) in enumerate(self.free)}


def mark_undetermined(problem: Problem, f: Fit) -> Fit:
    """Set ``f.idle``: the fitted parameters the prediction does not depend on at all — a
    zero Jacobian column, confirmed by an unchanged residual when the parameter moves a tenth
    of its range (a helmet's CG offset while no pitch joint lets the head rotate). Their
    fitted value is arbitrary, so resting on a bound says nothing, and they have no σ. (A
    zero column alone is not enough: least squares returned one for a damping V1 resting on
    its bound of 0, which does change the prediction.)"""
    if f.jac is None:
        return f
    cols = np.linalg.norm(f.jac, axis=0)
    r0, idle = None, []
    for i, ((name, p), c) in enumerate(zip(f.free, cols)):
        if c != 0.0:
            continue
        z = np.array(f.z, float)
        z[i] = z[i] + 0.1 if z[i] <= 0.9 else z[i] - 0.1
        r0 = problem.residual(f.spec) if r0 is None else r0
        if np.array_equal(problem.residual(spec_at(f.spec, f.free, z)), r0):
            idle.append(f"effects.{name}.{p.name}")
    f.idle = tuple(idle)
    return f


def bic(rss: float, n: int, k: int) -> float:
    """Gaussian BIC with the residual variance estimated: n·ln(RSS/n) + k·ln(n)."""
    return n * np.log(rss / n) + k * np.log(n)


def _quasi_random(k, m, seed):
    """m points in [0, 1]^k (Halton-like, deterministic)."""
    rng = np.random.default_rng(seed)
    base = (np.arange(m)[:, None] + rng.random((m, k))) / m
    for j in range(k):
        rng.shuffle(base[:, j])
    return base


def fit(problem: Problem, spec: ModelSpec, free: list, starts: int = 2, probes: int = 8,
        seed: int = 0, max_nfev: int | None = None, probe_effects=None,
        coarse: bool = True) -> Fit:
    """Bounded least squares of ``free`` parameters of ``spec`` (from the values in ``spec``
    or, for newly added effects, their typical values), best of ``starts`` runs: the given
    start plus the best ``starts − 1`` of ``probes`` quasi-random points (with one start: the
    better of the given start and the best probe). Probes vary only the parameters of
    ``probe_effects`` when given, the others staying at their start."""
    def resid(z):
        return problem.residual(spec_at(spec, free, z))
    z0 = unit_coordinates(spec, free)
    if not free:
        r = resid(z0)
        return Fit(spec, free, z0, float(r @ r), len(r), None, True, "nothing to fit")
    if coarse and problem.n > 400:
        # search at a third of the rate, then refine on the full record from that optimum
        c = fit(problem.coarse(), spec, free, starts, probes, seed, max_nfev, probe_effects,
                coarse=False)
        f = fit(problem, c.spec, free, starts=1, probes=0, max_nfev=2, coarse=False)
        # converged means the search converged; the short polish stops on its budget
        f.success, f.message = c.success, c.message
        return f
    candidates = [z0]
    if probes:
        pts = _quasi_random(len(free), probes, seed)
        if probe_effects is not None:
            fixed = np.array([name not in probe_effects for name, _ in free])
            pts[:, fixed] = z0[fixed]
        costs = [float(np.sum(resid(p) ** 2)) for p in pts]
        order = list(np.argsort(costs))
        if starts > 1:
            candidates += [pts[i] for i in order[:starts - 1]]
        elif costs[order[0]] < float(np.sum(resid(z0) ** 2)):
            candidates = [pts[order[0]]]          # one start: the best of typical and probes
    best = None
    for zs in candidates:
        try:
            # RSS to ~1e-5 relative is ~0.02 in ΔBIC (n ≈ 2000): tighter buys nothing
            sol = least_squares(resid, zs, bounds=(0.0, 1.0), diff_step=1e-4, x_scale=1.0,
                                ftol=1e-5, xtol=1e-5, max_nfev=max_nfev or 25 * (len(free) + 1),
                                method="trf")
        except (ValueError, FloatingPointError) as e:
            continue
        rss = float(sol.fun @ sol.fun)
        if best is None or rss < best[1]:
            best = (sol, rss)
    if best is None:
        r = resid(z0)
        return Fit(spec, free, z0, float(r @ r), len(r), None, False, "fit failed to start")
    sol, rss = best
    J = sol.jac
    # least squares can hand back a zero column for a parameter resting on its bound (seen
    # for a damping V1 at 0, which does change the prediction): such a column is taken again
    # by a one-sided difference into the range, so a σ of 0 is never reported for it
    for i in np.nonzero(np.linalg.norm(J, axis=0) == 0.0)[0]:
        z = np.array(sol.x, float)
        h = 1e-4 if z[i] + 1e-4 <= 1.0 else -1e-4
        z[i] += h
        J = J.copy() if J is sol.jac else J
        J[:, i] = (resid(z) - sol.fun) / h
    return Fit(spec_at(spec, free, sol.x), free, sol.x, rss, len(sol.fun), J,
               bool(sol.success), str(sol.message))

