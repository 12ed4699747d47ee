"""SAE J211-1 channel frequency class (CFC) filtering, via ``crashmetrics.signals.cfc_filter``.

That function implements J211-1 Appendix C (2-pole Butterworth forward + backward, pre-warped).
A hand-written copy agreed with it to 6e-16 in the interior, so we use the library.
CFC 60 is the default for comparisons: J211 names it for sled/seat acceleration, and it is
close to the 50 Hz low-pass the thesis applied to the L7 head and chest data (§5.1).
"""

import numpy as np
from crashmetrics.signals import cfc_filter as _cfc

DEFAULT_CFC = 60.0


def cfc_filter(y, t, cfc: float | None = DEFAULT_CFC):
    """Filter ``y`` sampled at uniform times ``t`` (s) with SAE J211 class ``cfc`` (None: off)."""
    y = np.asarray(y, float)
    if not cfc or len(y) < 8:
        return y.copy()
    return _cfc(np.asarray(t, float), y, float(cfc))
