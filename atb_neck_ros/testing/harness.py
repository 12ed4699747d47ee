"""The test harness behind the pytest plugin: isolated DDS domains, child processes stopped
by pid (SIGINT, then SIGKILL after a timeout), a collecting subscriber, and the files the
package ships. Importing it never imports rclpy.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Collector", "Domain", "L7_BAG", "L7_FITTED", "Procs", "margins", "pick_domain",
           "share_path"]

_PKG = Path(__file__).resolve().parents[1]


def share_path(relative: str) -> Path:
    """A file the package ships (``bags/...``, ``config/...``): the source tree of an editable
    install, else ``<prefix>/share/atb_neck_ros`` (colcon / pip data files)."""
    prefixes = [_PKG.parent, Path(sys.prefix) / "share" / "atb_neck_ros"]
    prefixes += [Path(p) / "share" / "atb_neck_ros"
                 for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for base in prefixes:
        if (base / relative).exists():
            return base / relative
    return prefixes[0] / relative


L7_BAG = share_path("bags/l7_drop_10g")   # a reconstruction from published peaks (README)
L7_FITTED = share_path("config/l7_fitted.yaml")


_picked: list = []


def pick_domain() -> int:
    """This process's test domain, the same at every call: ``ATB_NECK_TEST_DOMAIN`` if set
    (plus the pytest-xdist worker's number, gw<N>), else one in 120–199 no other process of
    ours holds (a lock file, as ``replay`` takes its domain; the first tried is 120 + pid %
    80), so concurrent test runs and their xdist workers never share one."""
    if not _picked:
        v = os.environ.get("ATB_NECK_TEST_DOMAIN")
        if v:
            _picked.append(int(v) + int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:] or 0))
        else:
            from ..ros.isolation import private_domain
            _picked.append(private_domain(120, 199))
    return _picked[0]


@dataclass(frozen=True)
class Domain:
    """An isolated DDS domain on loopback: ``env`` is what a process needs to join it."""

    id: int

    @property
    def env(self) -> dict:
        return {"ROS_DOMAIN_ID": str(self.id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}

    def environ(self) -> dict:
        return {**os.environ, **self.env}


class Procs:
    """Python child processes in their own session; ``stop_all`` ends every one still running
    (SIGINT, then SIGKILL after 3 s). ``env`` None = this process's environment at start."""

    def __init__(self, env: dict | None = None, cwd=None):
        self.procs, self.env, self.cwd = [], env, cwd

    def start(self, *args, log=None):
        """``sys.executable *args``; output to ``log`` (a path) if given, else a pipe."""
        out = open(log, "w") if log is not None else subprocess.PIPE
        p = subprocess.Popen([sys.executable, *map(str, args)], cwd=self.cwd,
                             env=dict(self.env if self.env is not None else os.environ),
                             stdout=out, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        if log is not None:
            out.close()
        self.procs.append(p)
        return p

    def sigint(self, p, timeout=2.0):
        """SIGINT and the exit code, or None if it did not stop within ``timeout`` s."""
        p.send_signal(signal.SIGINT)
        try:
            return p.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    @staticmethod
    def tail(p, lines=20) -> str:
        """The last ``lines`` of an ended process's piped output (for a failing assertion)."""
        if p.poll() is None or p.stdout is None:
            return ""
        try:
            return "\n".join(p.stdout.read().splitlines()[-lines:])
        except (OSError, ValueError):
            return ""

    def stop_all(self):
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(3)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def _known_types() -> dict:
    from ..messages import INPUT_TOPICS, PREDICTED_TOPICS
    return {**PREDICTED_TOPICS, **INPUT_TOPICS, "/predicted/head/residual": "sensor_msgs/msg/Imu",
            "/predicted/injury/brinkley": "geometry_msgs/msg/Vector3Stamped",
            "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray"}


class Collector:
    """Test subscriber: collects messages per topic (reliable QoS, depth 5000).

    ``topics``: a dict topic -> message class, or topic names the package knows (the
    predicted, input and diagnostics topics). ``msgs[topic]`` is the list received so far.
    """

    def __init__(self, node, topics):
        import rclpy
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        from ..ros.conversions import msg_class
        if not isinstance(topics, dict):
            known = _known_types()
            unknown = [t for t in topics if t not in known]
            if unknown:
                raise ValueError(f"unknown topic type for {unknown}: pass {{topic: class}}")
            topics = {t: msg_class(known[t]) for t in topics}
        self.node, self.msgs = node, {t: [] for t in topics}
        own = node.context is not rclpy.utilities.get_default_context()
        self._executor = rclpy.executors.SingleThreadedExecutor(context=node.context) \
            if own else None
        qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        for topic, cls in topics.items():
            node.create_subscription(cls, topic, lambda m, t=topic: self.msgs[t].append(m), qos)

    def __getitem__(self, topic):
        return self.msgs[topic]

    def spin_until(self, cond, timeout):
        """Spin the node until ``cond()`` or ``timeout`` s; returns ``cond()``."""
        import rclpy
        end = time.monotonic() + timeout
        while time.monotonic() < end and not cond():
            rclpy.spin_once(self.node, executor=self._executor, timeout_sec=0.05)
        return cond()

    def wait_for(self, topic, n, timeout=30.0):
        """The first ``n`` messages on ``topic``; fails the test if fewer arrive in time."""
        if not self.spin_until(lambda: len(self.msgs[topic]) >= n, timeout):
            raise AssertionError(f"{topic}: {len(self.msgs[topic])} of {n} messages after "
                                 f"{timeout:.0f} s")
        return self.msgs[topic][:n]


def margins(msg) -> tuple:
    """The five margins of a ``/predicted/injury/margin`` message (docs/design.md §6 layout):
    (axial N, shear N, moment N·m, 1 − Nij, DRI limit − DRI). None negative = within limits."""
    f, t = msg.wrench.force, msg.wrench.torque
    return (f.z, f.x, t.y, t.x, t.z)
