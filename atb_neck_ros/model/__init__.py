"""The head/neck model: segments, chain dynamics, joint laws (in ``effects/``), integrator."""

from .model import Model, ModelSpec, build, check_spec
from .segments import G, L7, Segments
from .simulator import FIELD, OUTPUT_FIELDS, Result, Simulator, simulate

__all__ = ["FIELD", "G", "L7", "Model", "ModelSpec", "OUTPUT_FIELDS", "Result", "Segments",
           "Simulator", "build", "check_spec", "simulate"]
