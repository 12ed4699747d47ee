"""numba, loaded once and quietly, and the small helpers other modules compile beside the
compiled kernel (model/kernel.py): the DTW of ISO/TS 18571, the bag writer's scatter."""

from __future__ import annotations


def load_numba():
    """numba, or None where it is not installed; its array library imported with scipy's
    BLAS hidden (:func:`_without_blas`)."""
    try:
        import numba
    except ImportError:
        return None
    _without_blas()
    return numba


_COMPILED: dict = {}


def compiled(fn, **options):
    """``fn`` compiled by numba (``njit``, cached on disk next to its module; in memory when
    that is not writable), made once per process; None without numba. For the helpers other
    modules compile beside the kernel (the DTW of ISO/TS 18571, the bag writer's scatter)."""
    if fn not in _COMPILED:
        numba = load_numba()
        out = None
        if numba is not None:
            try:
                out = numba.njit(cache=True, **options)(fn)
            except (RuntimeError, OSError):       # no writable cache location
                out = numba.njit(cache=False, **options)(fn)
        _COMPILED[fn] = out
    return _COMPILED[fn]


def _without_blas() -> None:
    """Import numba's array library with scipy's BLAS hidden. ``numba.np.arraymath`` imports
    ``scipy.linalg.cython_blas`` when it loads (on the first compiled call) only to decide
    whether np.dot-based functions compiled later may call BLAS: that import is scipy.linalg
    with scipy's array API layer, 0.4-0.7 s of every command here, for a kernel that is
    scalar code. Hidden, numba takes its loop fallback for those functions; the kernel's
    compiled code (and its cache) is the same."""
    import sys
    name = "scipy.linalg.cython_blas"
    if name in sys.modules or "numba.np.arraymath" in sys.modules:
        return
    sys.modules[name] = None            # "import" of it raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        if sys.modules.get(name, 0) is None:
            del sys.modules[name]
