#!/usr/bin/env python
"""Drive load for benchmarks and soak tests: a seat-drop specific-force record, as arrays, as
a bag, or published live at a fixed rate to a node (reusable: bench_node.py, bench_memory.py,
and soak tests that corrupt samples through ``corrupt``).

    benchmarks/drive_load.py --rate 1000 --seconds 600 [--topic /seat/imu]

publishes on the caller's ROS domain (set ROS_DOMAIN_ID and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and prints the count sent.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

G = 9.80665
DROP_PERIOD = 2.0          # s between drops in a long record: seated, free fall, impact


def seat_drop(t: np.ndarray, peak_g: float = 10.0, period: float = DROP_PERIOD,
              free_fall: float = 0.145, pulse: float = 0.08, x_frac: float = 0.1):
    """Seat specific force N×3 (m/s²) at stamps ``t`` (s): seated at 1 G, every ``period``
    s a free fall of ``free_fall`` s then a haversine impact of ``peak_g`` (the L7 shape)."""
    ph = np.mod(t, period) - 0.5 * period
    fz = np.full_like(t, G)
    fz[(ph >= -free_fall) & (ph < 0.0)] = 0.0
    hit = (ph >= 0.0) & (ph < pulse)
    fz[hit] = peak_g * G * np.sin(np.pi * ph[hit] / pulse) ** 2 + G * (ph[hit] / pulse)
    return np.c_[x_frac * (fz - G) * (fz > G), np.zeros_like(t), fz]


def write_drop_bag(path, seconds: float, rate: float = 1000.0, seed: int = 0):
    """A seat-drop bag like the L7 one (the L7 bag is a reconstruction from published peaks;
    this is synthetic): /seat/imu, /chest/imu, /head/imu at ``rate``, /head/position and
    /chest/position at rate/2, written as arrays (bagio.cdr, bagio.chunks)."""
    from atb_neck_ros import bagio
    from atb_neck_ros.bagio import cdr
    rng = np.random.default_rng(seed)
    n = int(round(seconds * rate))
    t = np.arange(n) / rate
    seat = seat_drop(t)
    chest = seat * np.array([1.0, 0.0, 1.1])
    head = seat * np.array([2.0, 0.0, 1.5])
    imus = {"/seat/imu": (seat, "seat"), "/chest/imu": (chest, "chest"),
            "/head/imu": (head, "head")}
    protos = {k: bagio.samples_like(bagio.imu_msg(0.0, fr, (0, 0, 0), lin_var=1e-2,
                                                  ang_var=1e-4), "sensor_msgs/msg/Imu", 1)
              for k, (_, fr) in imus.items()}
    point = bagio.samples_like(bagio.point_msg(0.0, "seat", (0, 0, 0)),
                               "geometry_msgs/msg/PointStamped", 1)
    block = 10000
    with bagio.BagWriter(path, {"generator": "benchmarks/drive_load.py (synthetic)"}) as w:
        for a in range(0, n, block):
            sl = slice(a, min(n, a + block))
            ns = np.round(t[sl] * 1e9).astype(np.int64)
            blocks = []
            for topic, (f, _) in imus.items():
                s = cdr.repeat(protos[topic], len(ns))
                cdr.set_stamps(s, ns)
                s["linear_acceleration"] = f[sl] + rng.normal(0, 0.1, (len(ns), 3))
                s["angular_velocity"][:, 1] = rng.normal(0, 0.01, len(ns))
                blocks.append((topic, "sensor_msgs/msg/Imu", ns, cdr.encode(s)))
            for topic in ("/head/position", "/chest/position"):
                s = cdr.repeat(point, len(ns[::2]))
                cdr.set_stamps(s, ns[::2])
                s["point"][:, 2] = rng.normal(0, 1e-4, len(s))
                blocks.append((topic, "geometry_msgs/msg/PointStamped", ns[::2],
                               cdr.encode(s)))
            w.write_arrays(blocks)
    return t, seat


def corrupt(k: int, sample: tuple) -> tuple:
    """Hook for soak tests: the k-th sample as sent (identity here; a soak test passes its
    own to inject NaN, duplicated stamps or gaps)."""
    return sample


class Publisher:
    """Publishes the seat-drop drive at ``rate`` Hz on ``topic`` (reliable, as the node's
    outputs), busy-waiting on a perf_counter schedule; ``on_sent(k, stamp_ns, t_perf)`` per
    sample, ``spin()`` between samples lets the caller receive; ``spin="sleep"`` sleeps until
    each sample is due (the caller receives in another thread)."""

    def __init__(self, node, topic="/seat/imu", rate=1000.0, transform=corrupt):
        from sensor_msgs.msg import Imu

        from atb_neck_ros.ros.node import OUT_QOS
        self.node, self.rate, self.transform = node, rate, transform
        self.pub = node.create_publisher(Imu, topic, OUT_QOS)
        self.msg = Imu()

    def run(self, n: int, on_sent=None, spin=None, start: int = 0):
        """Publish samples ``start`` .. ``start + n − 1`` (stamps continue across calls)."""
        import rclpy
        period_ns = int(round(1e9 / self.rate))
        stamps = 10**9 + np.arange(start, start + n, dtype=np.int64) * period_ns
        drive = seat_drop(stamps * 1e-9).tolist()
        msg, a = self.msg, self.msg.linear_acceleration
        t0 = time.perf_counter()
        for k, ns in enumerate(stamps.tolist()):
            due = t0 + k * period_ns * 1e-9
            while (now := time.perf_counter()) < due:
                if spin == "sleep":          # the OS wakes us ≈0.06 ms late: stamps are exact
                    time.sleep(due - now)
                elif spin is not None:
                    spin()
                else:
                    rclpy.spin_once(self.node, timeout_sec=0)
            fx, fy, fz = self.transform(start + k, drive[k])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10**9)
            a.x, a.y, a.z = float(fx), float(fy), float(fz)
            sent = time.perf_counter()
            self.pub.publish(msg)
            if on_sent is not None:
                on_sent(k, ns, sent)


def main():
    import os

    import rclpy
    ap = argparse.ArgumentParser()
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--seconds", type=float, default=600.0)
    ap.add_argument("--topic", default="/seat/imu")
    a = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init()
    node = rclpy.create_node("atb_neck_drive_load")
    try:
        n = int(a.seconds * a.rate)
        Publisher(node, a.topic, a.rate).run(n)
        print(f"sent {n} samples at {a.rate:g} Hz on {a.topic}")
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
