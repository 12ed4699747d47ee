"""Results cached by content (atb_neck_ros/cache.py): computed once, read back for the same
inputs, computed afresh when an input, the code or a library version changes, never when the
cache is off; an unreadable entry is computed again; two processes asking at once compute
once."""

import multiprocessing as mp
import time
import types

import numpy as np
import pytest

from atb_neck_ros import cache


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.setenv("ATB_NECK_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _counted():
    calls = []

    def compute(value="v"):
        calls.append(value)
        return {"value": value, "array": np.arange(3.0)}
    return calls, compute


def test_the_same_inputs_are_computed_once(here):
    calls, compute = _counted()
    a = np.linspace(0, 1, 5)
    first = cache.cached("k", (a, {"w": (0.05, 0.25)}), compute)
    again = cache.cached("k", (a.copy(), {"w": (0.05, 0.25)}), compute)
    assert calls == ["v"] and again["value"] == "v" and np.array_equal(again["array"], [0, 1, 2])
    assert first.keys() == again.keys()
    assert len(list((here / "k").glob("*.pkl"))) == 1


@pytest.mark.parametrize("other", [
    (np.linspace(0, 1, 5) + 1e-15, {"w": (0.05, 0.25)}),          # one value, one ulp away
    (np.linspace(0, 1, 5).astype(np.float32), {"w": (0.05, 0.25)}),   # same values, dtype
    (np.linspace(0, 1, 5), {"w": (0.05, 0.30)}),                  # an option
    (np.linspace(0, 1, 5).reshape(5, 1), {"w": (0.05, 0.25)}),    # a shape
])
def test_a_changed_input_is_computed_afresh(here, other):
    calls, compute = _counted()
    cache.cached("k", (np.linspace(0, 1, 5), {"w": (0.05, 0.25)}), compute)
    cache.cached("k", other, compute)
    assert len(calls) == 2


def test_changed_code_or_library_is_computed_afresh(here, tmp_path):
    src = tmp_path / "mod.py"
    src.write_text("X = 1\n")
    mod = types.SimpleNamespace(__name__="mod", __file__=str(src))
    calls, compute = _counted()
    cache.memo("m", mod, dists=("numpy",))((1,), compute)
    cache.memo("m", mod, dists=("numpy",))((1,), compute)
    assert len(calls) == 1
    src.write_text("X = 2\n")                                        # the code changed
    cache.memo("m", mod, dists=("numpy",))((1,), compute)
    cache.memo("m", mod, dists=("numpy", "no-such-distribution"))((1,), compute)
    assert len(calls) == 3


def test_off_computes_every_time(monkeypatch):
    monkeypatch.setenv("ATB_NECK_CACHE_DIR", "off")
    calls, compute = _counted()
    for _ in range(2):
        cache.cached("k", (1,), compute)
    assert len(calls) == 2 and cache.directory() is None


def test_an_unreadable_entry_is_computed_again(here):
    calls, compute = _counted()
    cache.cached("k", (1,), compute)
    [entry] = (here / "k").glob("*.pkl")
    entry.write_bytes(entry.read_bytes()[:10])                      # a torn write
    assert cache.cached("k", (1,), compute)["value"] == "v" and len(calls) == 2
    assert cache.cached("k", (1,), compute)["value"] == "v" and len(calls) == 2


def _slow(log):
    with open(log, "a") as fh:
        fh.write("computed\n")
    time.sleep(0.5)
    return 42


def _ask(args):
    folder, log = args
    import os
    os.environ["ATB_NECK_CACHE_DIR"] = folder
    return cache.cached("slow", ("same",), lambda: _slow(log))


def test_two_processes_asking_at_once_compute_once(here, tmp_path):
    log = tmp_path / "log"
    with mp.get_context("spawn").Pool(2) as pool:
        got = pool.map(_ask, [(str(here), str(log))] * 2)
    assert got == [42, 42] and log.read_text() == "computed\n"
