"""One worker pool per command, reused by every round of work that command farms out.

A diagnosis fits its candidates in rounds (the first round, then each greedy completeness
round), a ladder diagnoses once per step: each round used to start its own
``ProcessPoolExecutor`` and pay its workers' start-up and the pickled problem again. Here
the processes start once (on the first round that needs more than one) and stay until the
interpreter exits; each round's shared state (``init(*args)``, e.g. the fitting problem with
that round's baseline) is pickled once and installed in a worker before the first of that
round's jobs it runs, so every job sees exactly what a fresh pool's initializer gave it.
"""

from __future__ import annotations

import functools
import itertools
import pickle
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

_POOLS = {}                      # workers -> the executor (in the parent)
_ROUNDS = itertools.count()      # round keys (in the parent)
_ROUND = None                    # the round whose state this worker holds (in a worker)


def executor(workers: int) -> ProcessPoolExecutor:
    """The command's pool of ``workers`` processes (started on first use)."""
    ex = _POOLS.get(workers)
    if ex is None:
        ex = _POOLS[workers] = ProcessPoolExecutor(workers)
    return ex


def map_round(workers: int, init, args: tuple, fn, jobs):
    """``fn(job)`` for each job in the pool, in order as ``Executor.map`` yields them, each
    worker having run ``init(*args)`` for this round first. A pool found broken (a worker
    killed) is dropped, so the next round starts a new one."""
    blob = pickle.dumps(args, pickle.HIGHEST_PROTOCOL)
    task = functools.partial(_run, next(_ROUNDS), init, blob, fn)
    ex = executor(workers)
    try:
        yield from ex.map(task, jobs)
    except BrokenProcessPool:
        if _POOLS.get(workers) is ex:
            del _POOLS[workers]
        raise


def _run(key, init, blob, fn, job):
    global _ROUND
    if _ROUND != key:
        init(*pickle.loads(blob))
        _ROUND = key
    return fn(job)
