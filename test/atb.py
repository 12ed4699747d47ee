"""The ``atb-neck`` command for tests, and work shared by the tests of one session.

:func:`cli` runs a command in this process (``atb_neck_ros.cli.main``) and answers as
``subprocess.run(..., capture_output=True, text=True)`` would: a CompletedProcess with the exit
code, stdout and stderr (an uncaught exception: its traceback on stderr, exit 1, as Python
prints it). A spawned ``python -m atb_neck_ros.cli`` costs the interpreter, numpy/scipy and the
compiled kernel's load again every time; in process they are paid once per worker. A test about
processes (signals, pools, start-up, the README as typed, environment variables) spawns one
itself. The effect plugins a command loads (``--plugin``, a config's ``plugins:``) are
unregistered after it, as they go with a process that ends.

:func:`once` makes expensive results once per session for every pytest-xdist worker: the first
worker to ask builds them in a directory under the session's common base temp, under a file lock
(fcntl), and pickles the value; the others wait for the lock and read it.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import io
import os
import pickle
import shutil
import subprocess
import sys
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the suite's own command-line options (test/conftest.py: pytest_addoption), set when pytest
# configures, before any test module is collected: {"heldout_grid": "quick" | "full"}
OPTIONS = {"heldout_grid": "quick"}


def _stream():
    return io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="", write_through=True)


def _text(stream):
    stream.flush()
    return stream.buffer.getvalue().decode("utf-8")


def spawn(*args, cwd=ROOT, timeout=900, env=None):
    """``python -m atb_neck_ros.cli ARGS`` as a real process (CompletedProcess)."""
    return subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout, env=env)


def cli(*args, cwd=ROOT, timeout=None):
    """``atb-neck ARGS`` run in this process with ``cwd`` as the working directory; a
    CompletedProcess as :func:`spawn` gives (``timeout`` is accepted and not enforced)."""
    from atb_neck_ros.cli import main
    from atb_neck_ros.model.effects import REGISTRY, plugins
    argv = [str(a) for a in args]
    out, err = _stream(), _stream()
    here, registry, sources = os.getcwd(), dict(REGISTRY), dict(plugins.SOURCES)
    try:
        os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as e:             # argparse: usage errors and --help
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
                if not isinstance(e.code, (int, type(None))):
                    print(e.code, file=sys.stderr)
            except Exception:                   # what python -m prints, exit code 1
                traceback.print_exc()
                code = 1
    finally:
        os.chdir(here)
        for table, was in ((REGISTRY, registry), (plugins.SOURCES, sources)):
            table.clear()           # the plugins it loaded (--plugin, a config's plugins:)
            table.update(was)
    return subprocess.CompletedProcess(["atb-neck", *argv], code, _text(out), _text(err))


def key(*parts) -> str:
    """A short stable name for the inputs of a shared result (reprs of ``parts``)."""
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:16]


def session_dir(tmp_path_factory) -> Path:
    """The directory every worker of this pytest session shares (the parent of the workers'
    base temps under xdist; the base temp itself without it)."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent
    d = base / "shared"
    d.mkdir(exist_ok=True)
    return d


def once(tmp_path_factory, name, build):
    """``build(directory)`` once per session across workers: its value (pickled) and the files
    it wrote in ``directory`` are returned to every later caller with the same ``name``."""
    root = session_dir(tmp_path_factory)
    d, done = root / name, root / f"{name}.pickle"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if done.exists():
                return pickle.loads(done.read_bytes())
            shutil.rmtree(d, ignore_errors=True)        # a build that failed before
            d.mkdir()
            value = build(d)
            tmp = done.with_suffix(".tmp")
            tmp.write_bytes(pickle.dumps(value))
            tmp.replace(done)
            return value
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def private_copy(tmp_path_factory, name) -> Path:
    """A copy of the directory :func:`once` built under ``name``, this worker's own (for tests
    that write beside the shared files); symbolic links are copied as links."""
    d = tmp_path_factory.mktemp(name)
    shutil.copytree(session_dir(tmp_path_factory) / name, d, symlinks=True, dirs_exist_ok=True)
    return d
