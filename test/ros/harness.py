"""Launch-test style harness for our ROS tests: thin re-exports of the shipped pytest plugin's
helpers (``atb_neck_ros.testing``), kept so tests importing these names keep working.

Importing it puts this process on the isolated domain (``DOMAIN``, loopback only) before any
rclpy context is created; ``Procs`` starts children in the repository root.
"""

import os
from pathlib import Path

from atb_neck_ros import testing
from atb_neck_ros.testing import Collector, Domain

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = testing.pick_domain()
os.environ.update(Domain(DOMAIN).env)

__all__ = ["ROOT", "DOMAIN", "Procs", "Collector"]


class Procs(testing.Procs):
    """:class:`atb_neck_ros.testing.Procs` with the repository root as working directory."""

    def __init__(self, env=None):
        super().__init__(env=env, cwd=ROOT)
