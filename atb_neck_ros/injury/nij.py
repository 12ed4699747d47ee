"""Upper-neck injury criterion Nij and load margins (SPEC §5; 49 CFR 571.208 S6.6).

Signs at the occipital condyle, head on neck, head frame (SPEC §4.1): Fz > 0 tension,
Fz < 0 compression; My > 0 flexion, My < 0 extension.
"""

import numpy as np

MODES = ("TF", "TE", "CF", "CE")   # tension/compression × flexion/extension


def nij(fz, my, tol):
    """Nij = Fz/Fzc + My/Myc with the intercept of the loaded direction, and its mode.

    Parameters: fz (N), my (N·m), arrays or scalars; tol a ToleranceSet.
    Returns (nij, mode index into MODES) arrays.
    """
    fz, my = np.asarray(fz, float), np.asarray(my, float)
    tension, flexion = fz >= 0.0, my >= 0.0
    fzc = np.where(tension, tol.tension_c, tol.compression_c)
    myc = np.where(flexion, tol.flexion_c, tol.extension_c)
    value = np.abs(fz) / fzc + np.abs(my) / myc
    mode = np.where(tension, 0, 2) + np.where(flexion, 0, 1)
    return value, mode


def nij_risk(value, tol):
    """P(AIS2+) of the tolerance set's risk curve (Parr et al. 2013), or None if it has none."""
    if tol.risk_a is None:
        return None
    return 1.0 / (1.0 + np.exp(tol.risk_a - tol.risk_b * np.asarray(value, float)))


def margins(fx, fz, my, tol):
    """Remaining capacity before each limit for the direction currently loaded.

    Returns (axial N, shear N, moment N·m, 1 − Nij): limit − |load|; negative = exceeded.
    """
    fx, fz, my = (np.asarray(a, float) for a in (fx, fz, my))
    axial = np.where(fz >= 0.0, tol.tension_limit, tol.compression_limit) - np.abs(fz)
    shear = tol.shear_limit - np.abs(fx)
    moment = np.where(my >= 0.0, tol.flexion_limit, tol.extension_limit) - np.abs(my)
    value, _ = nij(fz, my, tol)
    return axial, shear, moment, tol.nij_limit - value
