"""Injury criteria: Nij and load margins at the occipital condyle, DRI from the seat."""

from .dri import DRIFilter, dri
from .nij import MODES, margins, nij, nij_risk
from .tolerances import ToleranceSet, tolerance_set, tolerance_sets

__all__ = ["DRIFilter", "MODES", "ToleranceSet", "dri", "margins", "nij", "nij_risk",
           "tolerance_set", "tolerance_sets"]
