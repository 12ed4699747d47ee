"""`atb-neck replay BAG --config CFG -o DIR`: node + recorder + player, the launch equivalent.

Children run on an isolated DDS domain on loopback; they are always stopped (SIGINT, then
SIGKILL after a timeout), also on Ctrl-C. The figures read from the recording are
``analysis.replay_summary``; the text a person reads is ``cli.format``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from .. import bagio, config
from ..errors import UserError
from ..messages import INPUT_TOPICS, PREDICTED_TOPICS
from .conversions import dds_env


def stop(proc, timeout=5.0):
    """SIGINT, wait, then SIGKILL; returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def start(args, env, log_path):
    fh = open(log_path, "w")
    return subprocess.Popen(args, env=env, stdout=fh, stderr=subprocess.STDOUT,
                            start_new_session=True)


def replay(bag_path, cfg_path, out, rate=1.0, domain_id=None, log=print, progress=None):
    """Run the replay; ``progress(elapsed_s, bag_s)`` is called about every 0.5 s while the
    player runs (default: a log line)."""
    cfg = config.load(cfg_path)
    bag = bagio.read_bag(bag_path)
    bag.get(cfg.drive_topic)
    out = Path(out)
    if out.exists():
        raise UserError(f"{out}: already exists; refusing to overwrite")
    out.parent.mkdir(parents=True, exist_ok=True)
    logs = out.parent / (out.name + "_logs")
    logs.mkdir(exist_ok=True)
    env = dds_env(domain_id if domain_id is not None else 100 + os.getpid() % 100)
    py = sys.executable
    duration = max(float(s.t[-1] - s.t[0]) for s in bag.series.values() if len(s))
    topics = list(PREDICTED_TOPICS) + ["/predicted/head/residual", "/diagnostics"] + \
        [t for t in INPUT_TOPICS if t in bag.topics]
    procs = []
    try:
        log(f"replay: domain {env['ROS_DOMAIN_ID']}, starting head_neck_node ({cfg_path})")
        node = start([py, "-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file",
                      str(cfg_path)], env, logs / "node.log")
        procs.append(node)
        rec = start([py, "-m", "atb_neck_ros.cli", "record", "-o", str(out), *topics], env,
                    logs / "record.log")
        procs.append(rec)
        time.sleep(2.0)
        for p, name, logname in ((node, "node", "node.log"), (rec, "recorder", "record.log")):
            if p.poll() is not None:
                lines = (logs / logname).read_text().strip().splitlines()
                raise UserError(f"{name} exited at start (code {p.returncode}): "
                                f"{lines[-1] if lines else 'no output'} (log: {logs / logname})")
        log(f"replay: playing {bag_path} ({duration:.2f} s of data at rate {rate})")
        player = start([py, "-m", "atb_neck_ros.cli", "play", str(bag_path), "--rate",
                        str(rate), "--delay", "1.0"], env, logs / "play.log")
        procs.append(player)
        t0 = time.monotonic()
        while player.poll() is None:
            time.sleep(0.5)
            el = time.monotonic() - t0
            if progress is not None:
                progress(el, duration / rate)
            else:
                log(f"replay: {el:5.1f} s elapsed (bag {duration / rate:.1f} s + start-up)")
        time.sleep(1.0)
    finally:
        codes = {}
        for p, name in zip(reversed(procs), ("player", "recorder", "node")[-len(procs):][::-1]):
            codes[name] = stop(p)
    log(f"replay: stopped children, exit codes {codes}; logs in {logs}")
    return out, codes
