"""Launch-test style harness: real node processes on an isolated DDS domain on loopback,
a test subscriber in this process, and every started process stopped by pid (SIGINT, then
SIGKILL after a timeout)."""

import os
import signal
import subprocess
import sys
import time

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
DOMAIN = 120 + os.getpid() % 80
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_DOMAIN_ID"] = str(DOMAIN)


class Procs:
    def __init__(self):
        self.procs = []

    def start(self, *args):
        p = subprocess.Popen([sys.executable, *map(str, args)], cwd=ROOT, env=dict(os.environ),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def sigint(self, p, timeout=2.0):
        """SIGINT and the exit code, or None if it did not stop within ``timeout`` s."""
        p.send_signal(signal.SIGINT)
        try:
            return p.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop_all(self):
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(3)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


class Collector:
    """Test subscriber: collects messages per topic (reliable QoS, depth 5000)."""

    def __init__(self, node, topics):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        self.node, self.msgs = node, {t: [] for t in topics}
        qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        for topic, cls in topics.items():
            node.create_subscription(cls, topic, lambda m, t=topic: self.msgs[t].append(m), qos)

    def spin_until(self, cond, timeout):
        import rclpy
        end = time.monotonic() + timeout
        while time.monotonic() < end and not cond():
            rclpy.spin_once(self.node, timeout_sec=0.05)
        return cond()


def previous_passes(col, min_samples=500):
    """(head-z RMS m/s², effects) of each completed pass the node reported on /diagnostics."""
    out = []
    for m in col.msgs["/diagnostics"]:
        d = {kv.key: kv.value for kv in m.status[0].values}
        if int(d["error_samples_previous_pass"]) > min_samples:
            out.append((float(d["rms_error_head_z_previous_pass_m_s2"]),
                        d["effects_previous_pass"]))
    return out


def set_parameter(node, cli, name, ptype, **value):
    """One SetParameters call on the node's service client; its result."""
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterValue
    from rcl_interfaces.srv import SetParameters
    p = Parameter(name=name, value=ParameterValue(type=ptype, **value))
    fut = cli.call_async(SetParameters.Request(parameters=[p]))
    rclpy.spin_until_future_complete(node, fut, timeout_sec=10)
    return fut.result().results[0]
