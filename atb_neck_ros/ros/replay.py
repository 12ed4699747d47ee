"""`atb-neck replay BAG --config CFG -o DIR`: node + recorder + player, the launch equivalent.

Children run on an isolated DDS domain on loopback; they are always stopped (SIGINT, then
SIGKILL after a timeout), also on Ctrl-C. Prints progress and a summary read from the recording.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .. import bagio, config
from ..errors import UserError
from ..model import G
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


def replay(bag_path, cfg_path, out, rate=1.0, domain_id=None, log=print):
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
        for p, name in ((node, "node"), (rec, "recorder")):
            if p.poll() is not None:
                raise UserError(f"{name} exited at start (code {p.returncode}); see "
                                f"{logs / (name if name == 'node' else 'record')}.log: "
                                + (logs / f"{'node' if name == 'node' else 'record'}.log")
                                .read_text().strip().splitlines()[-1:][0] if True else "")
        log(f"replay: playing {bag_path} ({duration:.2f} s of data at rate {rate})")
        player = start([py, "-m", "atb_neck_ros.cli", "play", str(bag_path), "--rate",
                        str(rate), "--delay", "1.0"], env, logs / "play.log")
        procs.append(player)
        t0 = time.monotonic()
        while player.poll() is None:
            time.sleep(0.5)
            el = time.monotonic() - t0
            log(f"replay: {el:5.1f} s elapsed (bag {duration / rate:.1f} s + start-up)")
        time.sleep(1.0)
    finally:
        codes = {}
        for p, name in zip(reversed(procs), ("player", "recorder", "node")[-len(procs):][::-1]):
            codes[name] = stop(p)
    log(f"replay: stopped children, exit codes {codes}; logs in {logs}")
    return out, codes


def summarize_recording(out, t_zero=None):
    """Peak predicted vs measured head z, compression, margins, error figures from a recording."""
    rec = bagio.read_bag(out)
    pred = rec.get("/predicted/head/imu")
    s = {"recording": str(out)}
    t_ref = t_zero if t_zero is not None else float(pred.t[0])
    kz = int(np.argmax(pred.values["lin"][:, 2]))
    s["predicted_head_z_peak_G"] = float(pred.values["lin"][kz, 2] / G)
    s["predicted_head_z_peak_t_ms"] = float((pred.t[kz] - t_ref) * 1e3)
    if "/head/imu" in rec.series and len(rec.series["/head/imu"]):
        m = rec.series["/head/imu"]
        km = int(np.argmax(m.values["lin"][:, 2]))
        s["measured_head_z_peak_G"] = float(m.values["lin"][km, 2] / G)
        s["measured_head_z_peak_t_ms"] = float((m.t[km] - t_ref) * 1e3)
        common, ip, im = np.intersect1d(np.round(pred.t * 1e6), np.round(m.t * 1e6),
                                        return_indices=True)
        after = pred.t[ip] >= t_ref
        e = pred.values["lin"][ip, 2][after] - m.values["lin"][im, 2][after]
        s["rms_error_head_z_m_s2"] = float(np.sqrt(np.mean(e ** 2))) if e.size else None
        s["samples_paired"] = int(len(common))
    j = rec.get("/predicted/neck/joint_states")
    s["max_compression_in"] = float(j.values["position"][:, 0].max() / 0.0254)
    mg = rec.get("/predicted/injury/margin")
    s["min_margin_axial_N"] = float(mg.values["force"][:, 2].min())
    s["min_margin_moment_Nm"] = float(mg.values["torque"][:, 1].min())
    s["min_margin_nij"] = float(mg.values["torque"][:, 0].min())
    s["samples_predicted"] = len(pred)
    return s
