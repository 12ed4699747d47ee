"""Launch-style tests run real processes over real DDS: on a busy 2-core machine one of them
can miss a deadline (graph discovery naming a publisher late, a node slow to stop). Each is
run once more on failure (pytest-rerunfailures, pinned in requirements.txt); a second failure fails."""

import importlib.util

import pytest

RERUNS = 1


def pytest_collection_modifyitems(config, items):
    if importlib.util.find_spec("pytest_rerunfailures") is None:
        return
    for item in items:
        if "test/ros/" in item.nodeid and not item.get_closest_marker("flaky"):
            item.add_marker(pytest.mark.flaky(reruns=RERUNS))
