"""Running error figures of predicted vs measured head channels (what the node reports live).

Pairs predicted and measured samples by stamp (either may arrive first); accumulates, after
onset, the RMS error per channel, the peak error, and the peak values and their times (for the
peak-time error). Pure Python, no rclpy.
"""

import math
from collections import OrderedDict

CHANNELS = ("head_fx", "head_fz", "head_rate")     # m/s², m/s², rad/s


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
        if not active:
            return residual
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

    def peak_time_error_ms(self):
        if self.peak_pred[1] is None or self.peak_meas[1] is None:
            return 0.0
        return (self.peak_pred[1] - self.peak_meas[1]) * 1e3
