"""The command's worker pool (analysis/pool.py): its processes start once and serve every
round, and each round's jobs see that round's state, as a fresh pool's initializer gave it."""

import os

from atb_neck_ros.analysis import pool

_STATE = None


def _set(value):
    global _STATE
    _STATE = value


def _job(x):
    return x, _STATE, os.getpid()


def test_rounds_see_their_own_state_in_the_same_processes():
    first = list(pool.map_round(2, _set, ("a",), _job, range(6)))
    second = list(pool.map_round(2, _set, ({"b": 1},), _job, range(6)))
    assert [r[:2] for r in first] == [(k, "a") for k in range(6)]          # in order
    assert [r[:2] for r in second] == [(k, {"b": 1}) for k in range(6)]
    pids = {r[2] for r in first + second}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2               # two workers, kept
    assert pool.executor(2) is pool.executor(2)


def test_a_pool_started_under_another_stamp_is_replaced():
    a = {r[2] for r in pool.map_round(2, _set, (1,), _job, range(4), stamp=("x",))}
    kept = pool.executor(2, ("x",))
    a |= {r[2] for r in pool.map_round(2, _set, (1,), _job, range(4), stamp=("x",))}
    assert pool.executor(2, ("x",)) is kept
    b = {r[2] for r in pool.map_round(2, _set, (1,), _job, range(4), stamp=("x", "plugin"))}
    assert pool.executor(2, ("x", "plugin")) is not kept and not (a & b)   # new processes
