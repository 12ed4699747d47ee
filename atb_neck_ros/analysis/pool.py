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

_POOLS = {}                      # workers -> (stamp, the executor) (in the parent)
_ROUNDS = itertools.count()      # round keys (in the parent)
_ROUND = None                    # the round whose state this worker holds (in a worker)


def executor(workers: int, stamp=None) -> ProcessPoolExecutor:
    """The command's pool of ``workers`` processes (started on first use). ``stamp``: what
    the workers must have inherited from this process when they started (e.g. the effects
    registered, plugins included); a pool started under another stamp is replaced."""
    held = _POOLS.get(workers)
    if held is not None and held[0] != stamp:
        held[1].shutdown(wait=True)
        held = None
    if held is None:
        held = _POOLS[workers] = (stamp, ProcessPoolExecutor(workers))
    return held[1]


def map_round(workers: int, init, args: tuple, fn, jobs, stamp=None):
    """``fn(job)`` for each job in the pool, in order as ``Executor.map`` yields them, each
    worker having run ``init(*args)`` for this round first (``stamp``: :func:`executor`). A
    pool found broken (a worker killed) is dropped, so the next round starts a new one."""
    blob = pickle.dumps(args, pickle.HIGHEST_PROTOCOL)
    task = functools.partial(_run, next(_ROUNDS), init, blob, fn)
    ex = executor(workers, stamp)
    try:
        yield from ex.map(task, jobs)
    except BrokenProcessPool:
        if workers in _POOLS and _POOLS[workers][1] is ex:
            del _POOLS[workers]
        raise


def _run(key, init, blob, fn, job):
    global _ROUND
    if _ROUND != key:
        init(*pickle.loads(blob))
        _ROUND = key
    return fn(job)
