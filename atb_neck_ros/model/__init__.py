"""The head/neck model: segments, chain dynamics, joint laws (in ``effects/``), integrator.
Names load on first use (``atb_neck_ros.lazy``): ``G`` costs no numpy."""

from ..lazy import exports

_NAMES = {**dict.fromkeys(("Model", "ModelSpec", "build", "check_spec"), ".model"),
          **dict.fromkeys(("G", "L7", "Segments"), ".segments"),
          **dict.fromkeys(("FIELD", "OUTPUT_FIELDS", "Result", "Simulator", "simulate"),
                          ".simulator")}
__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
