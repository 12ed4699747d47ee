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
from ..model.effects import plugins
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
        # plugins loaded here (--plugin) reach the node too; the config's it loads itself
        node = start([py, "-m", "atb_neck_ros.ros.node",
                      *[f"--plugin={src}" for src in plugins.SOURCES.values()], "--ros-args",
                      "--params-file", str(cfg_path)], env, logs / "node.log")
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
            log(f"replay: {el:5.1f} s elapsed (bag {duration / rate:.1f} s + start-up)")
        time.sleep(1.0)
    finally:
        codes = {}
        for p, name in zip(reversed(procs), ("player", "recorder", "node")[-len(procs):][::-1]):
            codes[name] = stop(p)
    log(f"replay: stopped children, exit codes {codes}; logs in {logs}")
    return out, codes


def print_summary(s, log=print):
    """The replay summary for a person: peaks with times, compression, injury, error."""
    ref = s.get("time_reference", "impact")
    log(f"head z specific-force peak (gravity removed: − 1 G): predicted "
        f"{s['predicted_head_z_peak_G']:.2f} G at {s['predicted_head_z_peak_t_ms']:.0f} ms, "
        f"measured "
        f"{s.get('measured_head_z_peak_G', float('nan')):.2f} G at "
        f"{s.get('measured_head_z_peak_t_ms', float('nan')):.0f} ms (from {ref})")
    if s.get("rms_error_head_z_m_s2") is not None:
        log(f"head z RMS error {s['rms_error_head_z_m_s2']:.3f} m/s² "
            f"({s['rms_error_head_z_m_s2'] / G:.4f} G) over {s['samples_paired']} samples")
    log(f"max neck compression {s['max_compression_in']:.3f} in")
    n = s["nij_peak"]
    log(f"peak Nij {n['value']:.3f} ({n['mode']}) at {n['t_ms']:.0f} ms; DRI {s['dri']:.2f}")
    a, m = s["min_margin_axial_N"], s["min_margin_moment_Nm"]
    log(f"min margins: axial {a['value']:.0f} N at {a['t_ms']:.0f} ms, moment "
        f"{m['value']:.1f} N·m at {m['t_ms']:.0f} ms")
    if s.get("provenance"):
        log(f"note: the bag is {s['provenance']}")
    log(f"recording: {s['recording']}")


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
    mg, load = rec.get("/predicted/injury/margin"), rec.get("/predicted/neck/load")

    def at(k, series):
        return float((series.t[k] - t_ref) * 1e3)
    for key, col, part in (("axial_N", 2, "force"), ("moment_Nm", 1, "torque")):
        k = int(np.argmin(mg.values[part][:, col]))
        s[f"min_margin_{key}"] = {"value": float(mg.values[part][k, col]), "t_ms": at(k, mg)}
    k = int(np.argmin(mg.values["torque"][:, 0]))             # torque.x = 1 − Nij
    fz, my = load.values["force"][k, 2], load.values["torque"][k, 1]
    s["nij_peak"] = {"value": float(1.0 - mg.values["torque"][k, 0]), "t_ms": at(k, mg),
                     "mode": ("T" if fz >= 0 else "C") + ("F" if my >= 0 else "E")}
    s["dri"] = float(18.0 - mg.values["torque"][-1, 2])       # torque.z = DRI margin (limit 18)
    return s
