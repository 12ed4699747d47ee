"""pytest fixtures for launch-test-style tests against ``head_neck_node`` (``pytest11`` plugin).

- ``ros_domain`` (session): an isolated DDS domain on loopback; sets ``ROS_DOMAIN_ID`` and
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in this process for the session.
- ``ros_node``: an rclpy node in the test process on that domain (its own context).
- ``ros_procs``: a :class:`~atb_neck_ros.testing.Procs` on the domain; stops what it started.
- ``head_neck_node``: ``head_neck_node(params_file=None, *ros_args)`` starts the node, waits
  until its outputs are on the graph and returns the process; after the test it is stopped by
  SIGINT and its exit code must be 0 (a node that exited by itself during the test fails too).
- ``play_bag``: ``play_bag(bag, topics=None, rate=1.0)`` plays a bag into the domain (``atb-neck
  play``; default topics: the bag's topics someone subscribes to), waits for the end and
  returns {topic: messages played}.
- ``collect_topics``: ``collect_topics(*topics)`` -> :class:`~atb_neck_ros.testing.Collector`.

rclpy is imported inside the fixtures only, so loading this plugin costs nothing.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from .harness import Collector, Domain, Procs, pick_domain

NODE_READY_TOPIC = "/predicted/head/imu"


@pytest.fixture(scope="session")
def ros_domain():
    d = Domain(pick_domain())
    saved = {k: os.environ.get(k) for k in d.env}
    os.environ.update(d.env)
    yield d
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@pytest.fixture
def ros_node(ros_domain):
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain.id)
    node = rclpy.create_node("atb_neck_test_probe", context=ctx)
    yield node
    node.destroy_node()
    ctx.try_shutdown()


@pytest.fixture
def ros_procs(ros_domain):
    procs = Procs(env=ros_domain.environ())
    yield procs
    procs.stop_all()


@pytest.fixture
def collect_topics(ros_node):
    def make(*topics):
        return Collector(ros_node, topics[0] if len(topics) == 1 and
                         isinstance(topics[0], dict) else topics)
    return make


@pytest.fixture
def head_neck_node(ros_node, ros_procs, tmp_path):
    started = []

    def start(params_file=None, *ros_args, ready_timeout=30.0):
        args = ["-m", "atb_neck_ros.ros.node"]
        if params_file is not None or ros_args:
            args.append("--ros-args")
        if params_file is not None:
            args += ["--params-file", str(params_file)]
        log = tmp_path / f"head_neck_node_{len(started)}.log"
        p = ros_procs.start(*args, *ros_args, log=log)
        p.log = log
        started.append(p)
        from ..model.figure import MEASURED_TOPICS       # here: loading the plugin stays cheap
        probe = Collector(ros_node, {})
        alive = sum(q.poll() is None for q in started)
        # ready = its output on the graph and its position readers too: discovery reports a
        # node's endpoints in no set order, and play_bag plays only topics someone reads
        up = probe.spin_until(lambda: p.poll() is not None or (
            ros_node.count_publishers(NODE_READY_TOPIC) >= alive and
            all(ros_node.count_subscribers(t) >= alive for t in MEASURED_TOPICS.values())),
            ready_timeout)
        if p.poll() is not None or not up:
            pytest.fail(f"head_neck_node did not come up (exit code {p.poll()}): "
                        f"{log.read_text().strip()[-500:]}", pytrace=False)
        return p

    yield start
    errors = []
    for p in started:
        try:
            p.wait(0.2)                      # already gone (or going) without our SIGINT?
        except subprocess.TimeoutExpired:
            pass
        if p.poll() is not None:
            errors.append(f"head_neck_node exited during the test with code {p.returncode}")
            continue
        code = ros_procs.sigint(p, 5.0)
        if code != 0:
            errors.append(f"head_neck_node exit code after SIGINT: {code} (log: {p.log})")
    if errors:
        pytest.fail("; ".join(errors), pytrace=False)


def _bag_counts(bag: Path) -> dict:
    """{topic: message count} from a bag directory's metadata.yaml (else by reading it)."""
    import yaml
    meta = bag / "metadata.yaml"
    if meta.is_file():
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        return {t["topic_metadata"]["name"]: int(t["message_count"])
                for t in info["topics_with_message_count"]}
    from .. import bagio
    b = bagio.read_bag(bag, keep_raw=True)
    return {t: len(v) for t, v in b.raw.items()}


@pytest.fixture
def play_bag(ros_node, ros_procs):
    def play(bag, topics=None, rate=1.0, delay=0.5, timeout=120.0, args=()):
        bag = Path(bag)
        counts = _bag_counts(bag)
        if topics is None:
            topics = [t for t in counts if ros_node.count_subscribers(t) > 0] or list(counts)
        p = ros_procs.start("-m", "atb_neck_ros.cli", "play", bag, "--rate", rate, "--delay",
                            delay, "--topics", *topics, *args)
        out, _ = p.communicate(timeout=timeout)
        assert p.returncode == 0, f"atb-neck play exited {p.returncode}: {out[-1000:]}"
        return {t: counts[t] for t in topics}
    return play
