import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros.model import G

SLIP = {"slip_joint": {"k1": 8756.34, "c1": 262.690}, "slip_hardening": {"k2": 689476.0}}


def haversine_drive(peak_g=11.26, dur=0.16, t_start=0.1, t_end=0.6, dt=1e-3, seated_until=None,
                    x_frac=0.0):
    """Free fall, then a haversine specific-force pulse of ``peak_g`` on z (and x_frac on x)."""
    t = np.arange(0.0, t_end, dt)
    pulse = np.where((t >= t_start) & (t < t_start + dur),
                     peak_g * G * np.sin(np.pi * (t - t_start) / dur) ** 2, 0.0)
    fz = pulse.copy()
    if seated_until is not None:
        fz[t < seated_until] = G
    return t, np.c_[x_frac * pulse, np.zeros_like(t), fz]


@pytest.fixture
def slip_effects():
    return {k: dict(v) for k, v in SLIP.items()}


def pytest_addoption(parser):
    parser.addoption("--heldout-grid", choices=("quick", "full"), default="quick",
                     help="the held-out grids of test/analysis/test_heldout_*.py: quick (CI, "
                          "the default) or full (every case of docs/diagnosis.md's grids)")


def pytest_configure(config):
    config.addinivalue_line("markers", "readme(command, ...): the documented command(s) this "
                            "test runs in the form README.md or docs/ shows (test/docs.py)")
    config.addinivalue_line("markers", "quotes(heading, ...): the docs section(s) whose quoted "
                            "output this test compares with a run (test/docs.py)")
    from test import atb
    atb.OPTIONS["heldout_grid"] = config.getoption("--heldout-grid")
    # results cached by content (atb_neck_ros/cache.py) go to one directory per test run,
    # shared by its xdist workers and the commands they spawn: a run neither reads entries a
    # user's commands or an earlier run made, nor leaves any in the user's cache
    if not hasattr(config, "workerinput"):           # the controller; workers inherit it
        os.environ["ATB_NECK_CACHE_DIR"] = str(Path(tempfile.gettempdir()) /
                                               f"atb_neck_test_cache_{os.getpid()}")


def pytest_unconfigure(config):
    if not hasattr(config, "workerinput"):           # the controller, after every worker
        run = os.environ.get("ATB_NECK_CACHE_DIR", "")
        if Path(run).name.startswith("atb_neck_test_cache_"):
            shutil.rmtree(run, ignore_errors=True)


# Modules whose tests take the longest (seconds over the module, CI's --durations on a fresh
# clone), run first: the xdist workers (scripts/test: --dist worksteal) then start on them and
# end on short tests, so no worker sits idle while the other finishes one long test. Others
# keep their collection order after these.
SLOW_FIRST = ("test/ros/test_faults.py", "test/analysis/test_heldout_verdicts.py",
              "test/analysis/test_heldout_chains.py", "test/analysis/test_population_cli.py",
              "test/analysis/test_report_browser.py", "test/bagio/test_recover.py",
              "test/analysis/test_volunteers.py", "test/ros/test_live_readme.py",
              "test/analysis/test_helmet_chain.py", "test/analysis/test_batch.py",
              "test/test_readme_loop.py", "test/test_readme_tutorial.py",
              "test/ros/test_hand_started.py", "test/analysis/test_iso18571.py",
              "test/analysis/test_signature.py")


def pytest_collection_modifyitems(config, items):
    rank = {m: k for k, m in enumerate(SLOW_FIRST)}

    def order(item):
        path = item.nodeid.split("::", 1)[0]
        return rank.get(path, len(rank))
    items.sort(key=order)               # stable: each module's tests stay in their order
