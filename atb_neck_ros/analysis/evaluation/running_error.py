"""Running error figures of predicted vs measured head channels (what the node reports live).

Pairs predicted and measured samples by stamp (either may arrive first); accumulates, after
onset, the RMS error per channel, the peak error, and the peak values and their times (for the
peak-time error). Before onset it keeps the residuals of the quiet segment: their noise is the
floor each channel's error is judged against (docs/design.md §7.2: the residual's noise, which
carries the drive sensor's noise through the model), so the error can be shown in units of its
floor, per channel and combined — the quantity the fits minimise. No rclpy.
"""

import math
from collections import OrderedDict, deque

import numpy as np

from .channels import Channel, noise_sigma

CHANNELS = ("head_fx", "head_fz", "head_rate")     # m/s², m/s², rad/s
QUIET_SAMPLES = 2000        # the last residuals before onset kept for the noise floor


def residual_noise(t, residual, t_end) -> float:
    """Noise σ of a residual (predicted − measured) in its quiet segment before ``t_end``
    (onset or impact): docs/design.md §7.2's floor, by the estimator of
    :func:`~atb_neck_ros.analysis.evaluation.channels.noise_sigma` (first differences, robust)."""
    t = np.asarray(t, float)
    return noise_sigma(Channel("residual", "", t, np.asarray(residual, float), np.zeros_like(t)),
                       t_end, None)


class RunningError:
    def __init__(self, capacity: int = 4000):
        self.capacity = capacity
        self.reset()

    def reset(self):
        self._pred, self._meas = OrderedDict(), OrderedDict()
        self.n = 0
        self.sq = [0.0] * len(CHANNELS)
        self.peak_err = [0.0] * len(CHANNELS)
        self.peak_pred = (-math.inf, None)    # (head_fz, t) peak so far
        self.peak_meas = (-math.inf, None)
        self._quiet = deque(maxlen=QUIET_SAMPLES)     # (t s, residual) before onset
        self._measured_any = [False] * len(CHANNELS)  # a channel never measured (no gyro)
        self._floor = None
        self._t_active = None                          # stamp of the first scored sample

    def _push(self, store, key, value):
        store[key] = value
        while len(store) > self.capacity:
            store.popitem(last=False)

    def add_predicted(self, stamp_ns: int, values, active: bool):
        """Returns the residual (predicted − measured) if the pair is complete, else None."""
        return self._match(stamp_ns, values, None, active)

    def add_measured(self, stamp_ns: int, values):
        return self._match(stamp_ns, None, values, None)

    def _match(self, key, pred, meas, active):
        if pred is not None:
            other = self._meas.pop(key, None)
            if other is None:
                self._push(self._pred, key, (pred, active))
                return None
            meas = other
        else:
            other = self._pred.pop(key, None)
            if other is None:
                self._push(self._meas, key, meas)
                return None
            pred, active = other
        residual = tuple(p - m for p, m in zip(pred, meas))
        for i, m in enumerate(meas):
            self._measured_any[i] = self._measured_any[i] or m != 0.0
        if not active:
            self._quiet.append((key * 1e-9, residual))
            return residual
        if self._t_active is None:
            self._t_active = key * 1e-9
        self.n += 1
        for i, (p, m) in enumerate(zip(pred, meas)):
            e = p - m
            self.sq[i] += e * e
            self.peak_err[i] = max(self.peak_err[i], abs(e))
        t = key * 1e-9
        if pred[1] > self.peak_pred[0]:
            self.peak_pred = (pred[1], t)
        if meas[1] > self.peak_meas[0]:
            self.peak_meas = (meas[1], t)
        return residual

    def rms(self):
        return [math.sqrt(s / self.n) if self.n else 0.0 for s in self.sq]

    def noise_floor(self):
        """Per channel, the noise σ of the residual in the quiet segment before onset (the
        estimator of :func:`~atb_neck_ros.analysis.evaluation.channels.noise_sigma`, ending 20 ms
        before the first scored sample), or None where it is unknown: no quiet segment yet (a pass
        that began after onset) or a channel never measured. Fixed once scoring starts."""
        if self._floor is None and self._t_active is not None:
            if len(self._quiet) < 20:
                return [None] * len(CHANNELS)
            t = np.array([q[0] for q in self._quiet])
            r = np.array([q[1] for q in self._quiet])
            self._floor = [residual_noise(t, r[:, i], self._t_active)
                           if self._measured_any[i] else None for i in range(len(CHANNELS))]
        return self._floor or [None] * len(CHANNELS)

    def over_noise(self):
        """(per-channel RMS error / noise floor, combined), None where unknown. Combined =
        RMS over channels and samples of the noise-whitened residual, √(mean_i (rms_i/σ_i)²):
        every channel has the same samples, so it is the figure a fit minimises."""
        ratios = [None if s is None or not self.n else r / s
                  for r, s in zip(self.rms(), self.noise_floor())]
        known = [x for x in ratios if x is not None]
        return ratios, (math.sqrt(sum(x * x for x in known) / len(known)) if known else None)

    def peak_time_error_ms(self):
        if self.peak_pred[1] is None or self.peak_meas[1] is None:
            return 0.0
        return (self.peak_pred[1] - self.peak_meas[1]) * 1e3


DIAGNOSTIC_NAMES = {"head_fx": ("head_x", "m_s2"), "head_fz": ("head_z", "m_s2"),
                    "head_rate": ("head_pitch_rate", "rad_s")}
UNKNOWN = "n/a"             # a figure not known yet (never NaN on a topic)


def noise_values(errors: RunningError, combined_previous=None) -> dict:
    """The /diagnostics key/values of the noise floors and the errors in their units:
    ``noise_floor_<channel>_<unit>``, ``error_over_noise_<channel>``,
    ``error_over_noise_combined`` (this pass) and ``error_over_noise_combined_previous_pass``."""
    def text(v, fmt):
        return UNKNOWN if v is None else format(v, fmt)
    ratios, combined = errors.over_noise()
    out = {}
    for (name, unit), floor, ratio in zip((DIAGNOSTIC_NAMES[c] for c in CHANNELS),
                                          errors.noise_floor(), ratios):
        out[f"noise_floor_{name}_{unit}"] = text(floor, ".5f")
        out[f"error_over_noise_{name}"] = text(ratio, ".3f")
    out["error_over_noise_combined"] = text(combined, ".3f")
    out["error_over_noise_combined_previous_pass"] = text(combined_previous, ".3f")
    return out
