"""JSON documents the package writes (``--json``, batch results, fit documents): one encoder.

NumPy scalars become plain numbers, a non-finite float becomes ``null`` (JSON has no NaN; a
reader gets an explicit "no value", never an invalid document), tuples become lists; keys
become strings. Results objects (``Diagnosis``) are dicts of such values already; their
fitted objects are attributes, not keys, so nothing internal reaches a document."""

from __future__ import annotations

import json
import math


def plain(o):
    """``o`` with every value JSON can hold (see the module docstring)."""
    if isinstance(o, dict):
        return {str(k): plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [plain(v) for v in o]
    if type(o).__module__ == "numpy" and hasattr(o, "item") and getattr(o, "ndim", 1) == 0:
        o = o.item()           # numpy scalars without importing numpy (the parser's path)
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def dumps(o, indent: int | None = 2) -> str:
    return json.dumps(plain(o), indent=indent)
