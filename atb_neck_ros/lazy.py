"""Lazy re-exports for package ``__init__`` files: a public name's module is imported when the
name is first used, so importing a package (or the ``atb-neck`` parser, or ``--help``) does
not pay for numpy, scipy, numba or rosbags' type store it does not need (PEP 562)."""

from __future__ import annotations

import importlib


def exports(package: str, names: dict):
    """``(__getattr__, __dir__)`` for ``package`` whose public ``names`` map each name to the
    submodule (relative, e.g. ``".model"``) that defines it; a submodule exported as itself
    maps its name to ``None``."""

    def __getattr__(name):
        try:
            where = names[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        if where is None:
            value = importlib.import_module(f"{package}.{name}")
        else:
            value = getattr(importlib.import_module(where, package), name)
        globals_of(package)[name] = value          # later look-ups skip this function
        return value

    def __dir__():
        return sorted(set(globals_of(package)) | set(names))

    return __getattr__, __dir__


def globals_of(package: str) -> dict:
    import sys
    return vars(sys.modules[package])
