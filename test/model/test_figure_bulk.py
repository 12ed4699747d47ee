"""The moving figure computed over a whole record at once (figure.bulk_frames,
messages.body_cdr_many) against the figure-by-figure path the node takes (stream_frames,
LiveFigure, body_cdr): the same figures at the same samples, the same bytes — with a trail
that grows then slides, a chest target that appears before the mask's (no registration
yet: nothing measured drawn), then both; and the decimation's binary search against the
Decimator's sample-by-sample rule on jittered stamps."""

import numpy as np
import pytest

from atb_neck_ros import config
from atb_neck_ros.messages import body_cdr, body_cdr_many
from atb_neck_ros.model import build, figure
from atb_neck_ros.model.simulator import simulate
from test.model.test_figure import FITTED


@pytest.fixture(scope="module")
def record():
    spec = config.load(FITTED).spec
    spec = spec.with_effect("helmet_mass", {"dm": 0.8, "dx": 0.02, "dz": 0.05})
    model = build(spec)
    rng = np.random.default_rng(7)
    t = np.arange(2500) / 1000.0
    f = np.c_[np.zeros_like(t), np.zeros_like(t), 9.80665 * (1 + 2 * np.sin(6 * t) ** 2)]
    rows = simulate(model, t, f).data
    ns = np.round(rows[:, 0] * 1e9).astype(np.int64)
    ms = ns[::3]
    measured = {"chest": (ms[40:], rng.normal(0, 0.01, len(ms) - 40),
                          rng.normal(0.3, 0.01, len(ms) - 40)),
                "mask": (ms[200:], rng.normal(0.1, 0.01, len(ms) - 200),
                         rng.normal(0.6, 0.01, len(ms) - 200))}
    return model, ns, rows, measured


def _one_by_one(model, ns, rows, measured):
    return {k: body_cdr(ns[k], p) for k, p in
            figure.stream_frames(model, ns, rows, 50.0, measured)}


def _bulk(model, ns, rows, measured):
    groups = figure.bulk_frames(model, ns, rows, 50.0, measured)
    return {k: b for at, p in groups for k, b in zip(at.tolist(), body_cdr_many(ns[at], p))}


@pytest.mark.parametrize("with_measured", [True, False])
def test_bulk_figures_are_the_node_figures_byte_for_byte(record, with_measured):
    model, ns, rows, measured = record
    measured = measured if with_measured else None
    want, got = _one_by_one(model, ns, rows, measured), _bulk(model, ns, rows, measured)
    assert len(want) == 125 and sorted(got) == sorted(want)
    assert all(got[k] == want[k] for k in want)
    texts = {b"measured (/chest/position, /head/position)" in b for b in want.values()}
    assert texts == ({True, False} if with_measured else {False})


def test_stamps_going_back_take_the_node_path(record):
    model, ns, rows, measured = record
    back = np.r_[ns[:1000], ns[:1000]]
    assert figure.bulk_frames(model, back, np.r_[rows[:1000], rows[:1000]], 50.0) is None
    shuffled = {"mask": tuple(a[::-1] for a in measured["mask"])}
    assert figure.bulk_frames(model, ns, rows, 50.0, shuffled) is None


def test_decimation_search_is_the_decimators_rule():
    rng = np.random.default_rng(3)
    ns = np.cumsum(rng.integers(0, 2_000_000, 20000)).astype(np.int64)   # jitter, repeats
    for rate in (50.0, 333.0, 1e4, 3e9):          # 3 GHz: a period of 0 ns, every sample
        d = figure.Decimator(rate)
        want = [k for k, s in enumerate(ns.tolist()) if d.due(s)]
        assert figure.decimate(ns, rate).tolist() == want
    assert len(figure.decimate(ns, 0.0)) == 0
