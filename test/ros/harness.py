"""Launch-test style harness for our ROS tests: thin re-exports of the shipped pytest plugin's
helpers (``atb_neck_ros.testing``), kept so tests importing these names keep working.

Importing it puts this process on the isolated domain (``DOMAIN``, loopback only) before any
rclpy context is created; ``Procs`` starts children in the repository root.
"""

import os
import time
from pathlib import Path

from atb_neck_ros import diagnostics as diag
from atb_neck_ros import testing
from atb_neck_ros.testing import Collector, Domain

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = testing.pick_domain()
os.environ.update(Domain(DOMAIN).env)

__all__ = ["ROOT", "DOMAIN", "Procs", "Collector", "call", "previous_passes", "set_parameter"]
CALL_TIMEOUT = 120.0    # s for a node to answer a service call (it may be busy starting up)


class Procs(testing.Procs):
    """:class:`atb_neck_ros.testing.Procs` with the repository root as working directory."""

    def __init__(self, env=None):
        super().__init__(env=env, cwd=ROOT)


def previous_passes(col, min_samples=500):
    """(head-z RMS m/s², effects) of each completed pass the node reported on /diagnostics."""
    out = []
    for m in col.msgs["/diagnostics"]:
        d = {kv.key: kv.value for kv in m.status[0].values}
        if int(d[diag.ERROR_SAMPLES_PREVIOUS_PASS]) > min_samples:
            out.append((float(d[diag.RMS_ERROR_HEAD_Z_PREVIOUS_PASS]),
                        d[diag.EFFECTS_PREVIOUS_PASS]))
    return out


def set_parameter(node, cli, name, ptype, **value):
    """One SetParameters call on the node's service client; its result."""
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterValue
    from rcl_interfaces.srv import SetParameters
    p = Parameter(name=name, value=ParameterValue(type=ptype, **value))
    return call(node, cli, SetParameters.Request(parameters=[p])).results[0]


def call(node, cli, request, timeout=CALL_TIMEOUT):
    """One service call and its response, waiting up to ``timeout`` s in all. A node's
    services are on the graph from its constructor, before it spins: one still warming up
    (the compiled model loads, or compiles on a cold cache) answers late, and a bounded
    ``spin_until_future_complete`` would hand back an unfinished future whose result is None.
    Fails naming the service and how long it waited."""
    import rclpy
    start = time.monotonic()
    assert cli.wait_for_service(timeout_sec=timeout), \
        f"service {cli.srv_name}: not on the graph after {timeout:.0f} s"
    fut = cli.call_async(request)
    ex = None if node.context is rclpy.utilities.get_default_context() else \
        rclpy.executors.SingleThreadedExecutor(context=node.context)
    while not fut.done() and time.monotonic() - start < timeout:
        rclpy.spin_until_future_complete(node, fut, executor=ex, timeout_sec=1.0)
    if not fut.done():
        cli.remove_pending_request(fut)
        raise AssertionError(f"service {cli.srv_name}: no answer {time.monotonic() - start:.0f} "
                             f"s after the call (is the node spinning?)")
    assert fut.result() is not None, f"service {cli.srv_name}: the call failed: " \
        f"{fut.exception()!r}"
    return fut.result()
