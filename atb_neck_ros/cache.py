"""Results cached by content: work a command would repeat exactly is read back instead.

A result is stored under the SHA-256 of everything it depends on — the input arrays' bytes,
the options, the source of the module that computes it and the versions of the libraries it
calls — so a changed input, option, module or library misses the cache and is computed
afresh; nothing has to be invalidated by hand. Used where a command repeats seconds of work
on identical inputs (``report --corridors``: ARCGen takes about a minute for seven records).

Where: ``$ATB_NECK_CACHE_DIR``, else ``$XDG_CACHE_HOME/atb_neck_ros``, else
``~/.cache/atb_neck_ros``; ``ATB_NECK_CACHE_DIR=off`` turns it off. Entries are pickles
written atomically by this user's own commands (a per-user cache, as joblib's); one that
cannot be read is computed again and overwritten. Two processes asking for the same entry at
once compute it once: the second waits on the first's lock (fcntl)."""

from __future__ import annotations

import contextlib
import hashlib
import os
import pickle
import tempfile
from pathlib import Path

OFF = "off"


def directory() -> Path | None:
    """The cache directory (module docstring), or None when it is turned off."""
    here = os.environ.get("ATB_NECK_CACHE_DIR")
    if here == OFF:
        return None
    if here:
        return Path(here)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "atb_neck_ros"


def digest(*parts) -> str:
    """SHA-256 of ``parts``: arrays by dtype, shape and bytes; dicts by sorted key; lists and
    tuples in order; anything else by its ``repr``."""
    h = hashlib.sha256()
    _feed(h, parts)
    return h.hexdigest()


def _feed(h, o) -> None:
    if hasattr(o, "tobytes") and hasattr(o, "dtype"):          # a numpy array or scalar
        h.update(f"a{o.dtype.str}{getattr(o, 'shape', ())}".encode())
        h.update(o.tobytes())
    elif isinstance(o, dict):
        h.update(b"d")
        for k in sorted(o, key=repr):
            _feed(h, k)
            _feed(h, o[k])
    elif isinstance(o, (list, tuple)):
        h.update(f"l{len(o)}".encode())
        for v in o:
            _feed(h, v)
    else:
        h.update(f"r{o!r}".encode())
    h.update(b";")


def source_of(module) -> str:
    """SHA-256 of a module's source file: a result depends on the code that made it."""
    return hashlib.sha256(Path(module.__file__).read_bytes()).hexdigest()


def cached(kind: str, parts, compute):
    """``compute()``, or the value stored for ``(kind, parts)`` by an earlier call."""
    root = directory()
    if root is None:
        return compute()
    folder = root / kind
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return compute()                    # an unwritable cache is no cache, not an error
    path = folder / f"{digest(kind, parts)}.pkl"
    with _locked(path.with_suffix(".lock")):
        try:
            with open(path, "rb") as fh:
                return pickle.load(fh)
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
            pass                            # absent, or unreadable: computed again
        value = compute()
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
        return value


@contextlib.contextmanager
def _locked(path: Path):
    import fcntl
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def memo(kind: str, *modules, dists=()):
    """``(parts, compute) -> value`` for a core function that takes a ``memo``: ``cached``
    under ``kind``, its key extended by the source of ``modules`` and the installed versions
    of the distributions ``dists`` (what the result depends on besides its inputs)."""
    from importlib import metadata

    def versions():
        out = []
        for d in dists:
            try:
                out.append((d, metadata.version(d)))
            except metadata.PackageNotFoundError:
                out.append((d, None))
        return out
    stamp = ([m.__name__ for m in modules], [source_of(m) for m in modules], versions())
    return lambda parts, compute: cached(kind, (stamp, parts), compute)
