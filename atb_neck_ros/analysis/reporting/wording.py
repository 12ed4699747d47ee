"""Numbers for people: a value rounded to its uncertainty, a fraction of a residual explained.

Shared by the command line and the HTML report, so both say a figure the same way."""

from __future__ import annotations

import math


def with_sigma(value: float, sigma: float | None, unit: str = "") -> str:
    """"28.9 ± 1.3 N·m/rad": σ to 2 significant digits and the value to the same decimal
    place (ISO/IEC Guide 98-3 §7.2.6 practice); without a usable σ, 4 significant digits."""
    u = f" {unit}" if unit else ""
    if sigma is None or not math.isfinite(sigma) or sigma <= 0 or not math.isfinite(value):
        return f"{value:.4g}{u}"
    place = 1 - int(math.floor(math.log10(sigma)))          # decimals for 2 digits of σ
    if place <= 0:
        q = 10 ** (-place)
        return f"{round(value / q) * q:.0f} ± {round(sigma / q) * q:.0f}{u}"
    return f"{value:.{place}f} ± {sigma:.{place}f}{u}"


def explained_words(fraction: float) -> str:
    """The share of the baseline residual a fit explains: "98.2 %"; a fit worse than none
    (below −100 %: more than twice the baseline's residual energy) says so instead of a
    large negative percentage."""
    if fraction >= -1.0:
        return f"{100.0 * fraction:.1f} %"
    return f"none: worse than the baseline (residual energy × {1.0 - fraction:.3g})"
