"""Drop-tower drive histories in specific force (seat frame, m/s²): seated 1 G, release,
free fall, a decelerator pulse, at rest after."""

import numpy as np

from ..model import G


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def drop_pulse(t, t_impact, peak_g, rise, fall, seated=0.15, release=0.005, jerk=0.0, hold=0.0):
    """Seat z specific force: 1 G seated until ``seated``, free fall (0) from release to impact,
    then a pulse rising over ``rise`` s to ``peak_g`` (gravity removed, so + 1 G specific) and
    decaying over ``fall`` s to 1 G (at rest on the decelerator). ``jerk`` in [0, 1) sharpens
    the onset (0 = sin² rise); ``hold`` s at the peak between rise and fall."""
    tau = t - t_impact
    fz = G * (1.0 - smoothstep((t - seated) / release))           # release to free fall
    up = (tau >= 0) & (tau < rise)
    x = np.clip(tau / rise, 0, 1)
    shape_up = (1 - jerk) * np.sin(0.5 * np.pi * x) ** 2 + jerk * np.sin(0.5 * np.pi * x)
    fz = np.where(up, (peak_g + 1.0) * G * shape_up, fz)
    fz = np.where((tau >= rise) & (tau < rise + hold), (peak_g + 1.0) * G, fz)
    down = (tau >= rise + hold) & (tau < rise + hold + fall)
    y = np.clip((tau - rise - hold) / fall, 0, 1)
    fz = np.where(down, G + peak_g * G * np.cos(0.5 * np.pi * y) ** 2, fz)
    fz = np.where(tau >= rise + hold + fall, G, fz)
    return fz


def bump(t, t_peak, width, amplitude):
    """A sin² bump of ``amplitude`` centred on ``t_peak``, ``width`` s wide."""
    x = (t - t_peak) / width + 0.5
    return np.where((x > 0) & (x < 1), amplitude * np.sin(np.pi * x) ** 2, 0.0)
