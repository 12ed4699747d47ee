#!/usr/bin/env python
"""Node latency and throughput on loopback (issue: live node).

In one run: the real head_neck_node and an echo node (same I/O, no model) each get a reliable
1 kHz drive from this process, in PAIRS interleaved node/echo pairs (the median ratio is the
figure; one pair alone varied 1.06-1.49 here); latency = drive publish -> predicted/head/imu receipt (matched by
stamp). Reports median/p99 latency, their ratio, dropped samples over N at 1 kHz, and the
highest rate (of a ladder) sustained with zero drops and median latency < 5 ms. Each process is started and stopped by
pid on an isolated domain (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
"""

import os
import signal
import statistics
import subprocess
import sys
import time

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_DOMAIN_ID"] = str(200 + os.getpid() % 30)

import rclpy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from atb_neck_ros.ros.node import OUT_QOS  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PAIRS = 5


def run_against(cmd, n, rate_hz):
    proc = subprocess.Popen([sys.executable, *cmd], cwd=os.path.dirname(HERE),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    node = rclpy.create_node("atb_neck_bench_driver")
    sent, got = {}, {}
    pub = node.create_publisher(Imu, "/seat/imu", OUT_QOS)

    def on_pred(m):
        got[m.header.stamp.sec * 10**9 + m.header.stamp.nanosec] = time.perf_counter()
    node.create_subscription(Imu, "/predicted/head/imu", on_pred, OUT_QOS)
    try:
        end = time.monotonic() + 20
        while time.monotonic() < end and (pub.get_subscription_count() == 0 or
                                          node.count_publishers("/predicted/head/imu") == 0):
            rclpy.spin_once(node, timeout_sec=0.05)
        time.sleep(1.0)                                    # let the node switch QoS
        for _ in range(10):
            rclpy.spin_once(node, timeout_sec=0.05)
        period = 1.0 / rate_hz
        t0 = time.perf_counter()
        msg = Imu()
        for k in range(n):
            due = t0 + k * period
            while time.perf_counter() < due:
                rclpy.spin_once(node, timeout_sec=0)
            ns = 10**9 + k * int(period * 1e9)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
            msg.linear_acceleration.z = 9.80665
            sent[ns] = time.perf_counter()
            pub.publish(msg)
        end = time.monotonic() + 3
        while time.monotonic() < end and len(got) < n:
            rclpy.spin_once(node, timeout_sec=0.01)
    finally:
        node.destroy_node()
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(3)
        except subprocess.TimeoutExpired:
            proc.kill()
    lat = sorted((got[k] - sent[k]) * 1e3 for k in sent if k in got)
    return {"dropped": n - len(lat), "median_ms": statistics.median(lat) if lat else None,
            "p99_ms": lat[int(0.99 * len(lat)) - 1] if lat else None}


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    rclpy.init()
    node_cmd = ["-m", "atb_neck_ros.ros.node"]
    echo_cmd = [os.path.join(HERE, "echo_node.py")]
    ratios = []
    for trial in range(PAIRS):             # interleaved pairs: loopback timing drifts
        e = run_against(echo_cmd, n, 1000.0)
        m = run_against(node_cmd, n, 1000.0)
        ratios.append(m["median_ms"] / e["median_ms"])
        print(f"pair {trial + 1}: echo median {e['median_ms']:.3f} ms (p99 "
              f"{e['p99_ms']:.3f}, dropped {e['dropped']}/{n}); node median "
              f"{m['median_ms']:.3f} ms (p99 {m['p99_ms']:.3f}, dropped {m['dropped']}/{n}); "
              f"ratio {ratios[-1]:.2f}")
    print(f"median latency ratio node/echo over {PAIRS} pairs: {statistics.median(ratios):.2f} "
          f"(range {min(ratios):.2f}-{max(ratios):.2f})")
    best = None
    for rate in (2000.0, 3000.0, 4000.0, 5000.0):
        r = run_against(node_cmd, 4000, rate)
        print(f"node  @{rate / 1000:.0f} kHz: dropped {r['dropped']}/4000, "
              f"median {r['median_ms']:.3f} ms")
        if r["dropped"] or r["median_ms"] > 5.0:      # queueing is not sustaining
            break
        best = rate
    print(f"highest drive rate sustained without drops: "
          f"{'below 2 kHz' if best is None else f'{best / 1000:.0f} kHz'}")
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
