"""A node's services are on the graph from its constructor, before it spins: one busy
starting up (head_neck_node loads its compiled model before spinning; from a fresh colcon
install, with no kernel cache, it compiles it first) answers late. A call bounded by a
single short ``spin_until_future_complete`` then reads the result of an unfinished future,
None (the colcon test's ``'NoneType' object has no attribute 'values'``);
``harness.call`` waits for the answer within its deadline, and says so when there is none."""

import threading

import pytest

from test.ros.harness import Procs, call

rclpy = pytest.importorskip("rclpy")
# a node that spins only once the test creates the file argv[1] (busy until then)
LATE = ("import os, sys, time, rclpy; rclpy.init(); n = rclpy.create_node('atb_neck_late_node'); "
        "n.declare_parameter('drive_topic', '/seat/imu'); print('up', flush=True)\n"
        "while not os.path.exists(sys.argv[1]): time.sleep(0.05)\n"
        "rclpy.spin(n)")


@pytest.fixture
def late_node(tmp_path):
    from rcl_interfaces.srv import GetParameters
    procs, release = Procs(), tmp_path / "release"
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("atb_neck_call_probe", context=ctx)
    try:
        p = procs.start("-c", LATE, release)
        assert p.stdout.readline().strip() == "up"
        yield node, node.create_client(GetParameters, "/atb_neck_late_node/get_parameters"), \
            release
    finally:
        procs.stop_all()
        node.destroy_node()
        ctx.try_shutdown()


def test_a_short_bounded_wait_reads_none_from_a_node_not_spinning_yet(late_node):
    from rcl_interfaces.srv import GetParameters
    node, cli, _ = late_node
    assert cli.wait_for_service(timeout_sec=30)          # on the graph, not answering yet
    fut = cli.call_async(GetParameters.Request(names=["drive_topic"]))
    ex = rclpy.executors.SingleThreadedExecutor(context=node.context)
    rclpy.spin_until_future_complete(node, fut, executor=ex, timeout_sec=0.5)
    assert not fut.done() and fut.result() is None
    cli.remove_pending_request(fut)


def test_call_waits_for_the_answer(late_node):
    from rcl_interfaces.srv import GetParameters
    node, cli, release = late_node
    threading.Timer(2.0, release.touch).start()          # busy for 2 s after the call
    got = call(node, cli, GetParameters.Request(names=["drive_topic"]), timeout=60)
    assert got.values[0].string_value == "/seat/imu"


def test_call_fails_naming_the_service_when_no_answer_comes(late_node):
    from rcl_interfaces.srv import GetParameters
    node, cli, _ = late_node
    assert cli.wait_for_service(timeout_sec=30)
    with pytest.raises(AssertionError, match="atb_neck_late_node/get_parameters: no answer"):
        call(node, cli, GetParameters.Request(names=["drive_topic"]), timeout=1.0)
