"""`atb-neck replay BAG --config CFG -o DIR`: node + recorder + player, the launch equivalent.

Lossless, or it says what it lost. From the input bag it knows how many messages the
recording must hold per topic: every message of every played topic, and one message per
predicted topic for each drive sample the node steps on (``drive_guard.stepped_count``). After
the player has published everything (and its reliable writers are acknowledged), replay waits
until the recorder's metadata.yaml (refreshed while it records) shows every expected count, or
``STALL_TIMEOUT`` s pass without progress (at most ``DRAIN_TIMEOUT``); only then it stops the
recorder, which drains and closes the bag. :class:`ReplayResult` carries per topic the recorded
and expected counts; a shortfall makes ``exit_code`` 3.

The DDS boundary: children run on a private domain (``isolation.private_domain``), loopback
discovery unless the user set a range, each in its own process group with a parent-death
signal; they are always stopped (SIGINT, then SIGKILL after a timeout) — also on Ctrl-C, on
SIGTERM, when one child dies, and (by the kernel) when replay itself is killed.

The figures read from the recording are ``analysis.recordings.replay_summary``; the text a person
reads is ``cli.format``.
"""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .. import bagio, config, drive_guard
from ..bagio import recover
from ..errors import UserError
from ..messages import BODY_TOPIC, INPUT_TOPICS, PREDICTED_TOPICS
from ..model.effects import plugins
from . import isolation

RESIDUAL, DIAGNOSTICS = "/predicted/head/residual", "/diagnostics"
BRINKLEY = "/predicted/injury/brinkley"         # one per drive sample, like PREDICTED_TOPICS
DRAIN_TIMEOUT, STALL_TIMEOUT = 600.0, 15.0     # s: at most, and without any progress
PLAY_WAIT, PLAY_DELAY = 30.0, 0.5              # s: the player's discovery wait and delay
# s beyond the bag's own playing time before a silent player is a stall: its own bounds and
# 30 s for its start-up (imports and DDS on a saturated CPU)
PLAY_BOUND = PLAY_WAIT + PLAY_DELAY + 30.0
EXIT_CHILD_FAILED, EXIT_INCOMPLETE = 1, 3


def stop(proc, timeout=5.0):
    """SIGINT, wait, then SIGKILL (the child's whole process group); returns the exit code."""
    return isolation.stop(proc, timeout)


def start(args, env, log_path):
    return isolation.start(args, env, log_path)


@dataclass
class ReplayResult:
    out: Path
    codes: dict                                  # child -> exit code
    topics: dict = field(default_factory=dict)   # topic -> {"recorded": N, "expected": M|None}
    problems: list = field(default_factory=list)  # child deaths, timeouts, a reindexed bag

    @property
    def missing(self) -> dict:
        """topic -> messages the recording lacks."""
        return {t: c["expected"] - c["recorded"] for t, c in self.topics.items()
                if c["expected"] is not None and c["recorded"] < c["expected"]}

    @property
    def exit_code(self) -> int:
        if self.missing:
            return EXIT_INCOMPLETE
        return 0 if all(c == 0 for c in self.codes.values()) else EXIT_CHILD_FAILED


def expected_counts(bag_path, drive_topic) -> dict:
    """topic -> messages a lossless replay records: each played topic whole, and one per
    predicted topic for each drive sample the node steps on."""
    bag = bagio.read_bag(bag_path, keep_raw=True)
    bag.get(drive_topic)
    out = {t: len(bag.raw[t]) for t in INPUT_TOPICS if t in bag.raw}
    msgs = (bagio.TYPESTORE.deserialize_cdr(d, bag.topics[drive_topic])
            for _, d in sorted(bag.raw[drive_topic], key=lambda e: e[0]))
    n = drive_guard.stepped_count(
        (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.linear_acceleration.x,
         m.linear_acceleration.y, m.linear_acceleration.z) for m in msgs)
    out.update({t: n for t in (*PREDICTED_TOPICS, BRINKLEY)})
    return out


def replay_custom(cfg_path, cfg, rate) -> dict:
    """What the recording says of the replay itself (custom_data ``replay.<key>``)."""
    import datetime
    import json
    return {"config": str(cfg_path), "rate": repr(float(rate)),
            "node_parameters": json.dumps(config.to_params(cfg), sort_keys=True),
            "start_time": datetime.datetime.now(datetime.timezone.utc).isoformat(
                timespec="seconds")}


def _recorded(out: Path) -> dict:
    """topic -> count from the recorder's metadata.yaml (written atomically while recording)."""
    try:
        info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        return {t["topic_metadata"]["name"]: int(t["message_count"])
                for t in info.get("topics_with_message_count") or []}
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}


def _progress(got, expected) -> tuple:
    """The counts that tell progress: the expected topics' (the node's /diagnostics arrive
    every 0.2 s whatever happens, and would make a stalled replay look busy)."""
    return tuple(got.get(t, 0) for t in expected)


def _raise_on_signal(*_):
    raise KeyboardInterrupt


def _check_alive(children, logs):
    for name, p in children.items():
        if p.poll() is not None:
            log_file = logs / f"{name}.log"
            lines = log_file.read_text().strip().splitlines() if log_file.exists() else []
            return (f"{name} exited early (code {p.returncode}): "
                    f"{lines[-1] if lines else 'no output'} (log: {log_file})")
    return None


def replay(bag_path, cfg_path, out, rate=1.0, domain_id=None, log=print,
           progress=None) -> ReplayResult:
    """Run the replay; ``progress(elapsed_s, bag_s)`` is called about every 0.5 s while the
    player runs (default: a log line)."""
    cfg = config.load(cfg_path)
    expected = expected_counts(bag_path, cfg.drive_topic)
    bag = bagio.read_bag(bag_path)
    out = Path(out)
    if out.exists():
        raise UserError(f"{out}: already exists; refusing to overwrite")
    out.parent.mkdir(parents=True, exist_ok=True)
    logs = out.parent / (out.name + "_logs")
    logs.mkdir(exist_ok=True)
    env = isolation.child_env(domain_id if domain_id is not None else
                              isolation.private_domain())
    py = sys.executable
    duration = max(float(s.t[-1] - s.t[0]) for s in bag.series.values() if len(s))
    played = [t for t in INPUT_TOPICS if t in bag.topics]
    topics = list(PREDICTED_TOPICS) + [BRINKLEY, RESIDUAL, DIAGNOSTICS, BODY_TOPIC] + played
    # the player starts when its reliable readers are there: the recorder on every topic, and
    # the node on its drive (its measured-head subscription is best-effort, not waited for)
    readers = [f"{t}={1 + (t == cfg.drive_topic)}" for t in played]
    children, codes, problems = {}, {}, []
    old_term = signal.signal(signal.SIGTERM, _raise_on_signal)
    try:
        log(f"replay: domain {env['ROS_DOMAIN_ID']}, starting head_neck_node ({cfg_path})")
        # plugins loaded here (--plugin) reach the node too; the config's it loads itself
        children["node"] = start([py, "-m", "atb_neck_ros.ros.node",
                                  *[f"--plugin={src}" for src in plugins.SOURCES.values()],
                                  "--ros-args", "--params-file", str(cfg_path)], env,
                                 logs / "node.log")
        children["record"] = start([py, "-m", "atb_neck_ros.cli", "record", "-o", str(out),
                                    "--source", str(bag_path),
                                    *[f"--meta=replay.{k}={v}" for k, v in
                                      replay_custom(cfg_path, cfg, rate).items()],
                                    *topics], env, logs / "record.log")
        end = time.monotonic() + 2.0
        while time.monotonic() < end and not _check_alive(children, logs):
            time.sleep(0.1)
        why = _check_alive(children, logs)
        if why:
            raise UserError(why.replace("exited early", "exited at start"))
        log(f"replay: playing {bag_path} ({duration:.2f} s of data at rate {rate})")
        children["play"] = start([py, "-m", "atb_neck_ros.cli", "play", str(bag_path),
                                  "--rate", str(rate), "--delay", str(PLAY_DELAY),
                                  "--wait-timeout", str(PLAY_WAIT), "--wait-for", *readers],
                                 env, logs / "play.log")
        waited, stopped = _await_player(children, out, expected, logs, duration / rate, log,
                                        progress)
        problems += waited
        if not problems:
            # stopped by us: every message recorded, only acknowledgements outstanding
            play = children.pop("play")
            codes["player"] = 0 if stopped else play.returncode
            problems += _drain(out, expected, children, logs, log)
    finally:
        for name in ("play", "record", "node"):       # the player, then the recorder, last the node
            if name in children:
                codes[{"play": "player", "record": "recorder"}.get(name, name)] = \
                    stop(children[name], 10.0 if name == "record" else 5.0)
        signal.signal(signal.SIGTERM, old_term)
    if recover.damage(out):                          # the recorder was killed: mend the bag
        rec = recover.reindex(out, log=lambda *_: None)
        problems.append(f"the recorder did not close {out}; reindexed: {rec.describe()}")
    got = _recorded(out)
    counts = {t: {"recorded": got.get(t, 0), "expected": expected.get(t)}
              for t in list(expected) + [RESIDUAL, DIAGNOSTICS]}
    log(f"replay: stopped children, exit codes {codes}; logs in {logs}")
    return ReplayResult(out, codes, counts, problems)


def _await_player(children, out, expected, logs, play_s, log, progress) -> tuple:
    """While the player runs: progress, and problems. The player ends once every reliable
    reader has acknowledged its messages (at most ``player.ACK_TIMEOUT``); a reader that never
    does would hold the replay that long (seen once in five replays on a saturated CPU, 400 s
    and more). So the recording decides: complete, and the player is stopped (it only waits
    for acknowledgements; code 0); nothing recorded for ``STALL_TIMEOUT`` s after the player's
    own bounds (discovery wait, delay, the bag at its rate) and it is a problem (stopped with
    the others). Returns (problems, stopped: the player was stopped here, complete)."""
    t0 = time.monotonic()
    last, last_change = None, t0
    while children["play"].poll() is None:
        why = _check_alive({k: p for k, p in children.items() if k != "play"}, logs)
        if why:
            return [why], False
        time.sleep(0.5)
        now = time.monotonic()
        el = now - t0
        if progress is not None:
            progress(el, play_s)
        else:
            log(f"replay: {el:5.1f} s elapsed (bag {play_s:.1f} s + start-up)")
        got = _recorded(out)
        if (seen := _progress(got, expected)) != last:
            last, last_change = seen, now
        if all(got.get(t, 0) >= n for t, n in expected.items()):
            if children["play"].poll() is None:     # still waiting for acknowledgements
                stop(children["play"])
                return [], True
            return [], False
        if el > PLAY_BOUND + play_s and now - last_change > STALL_TIMEOUT:
            short = {t: n - got.get(t, 0) for t, n in expected.items() if got.get(t, 0) < n}
            return [f"the player was still running after {el:.0f} s with nothing new recorded "
                    f"for {now - last_change:.0f} s; stopped it: still missing "
                    + ", ".join(f"{t} {n}" for t, n in short.items())], False
    return [], False


def _drain(out, expected, children, logs, log):
    """Wait until the recording holds every expected message (or a timeout); problems."""
    t0 = time.monotonic()
    last, last_change = None, t0
    while True:
        got = _recorded(out)
        short = {t: n - got.get(t, 0) for t, n in expected.items() if got.get(t, 0) < n}
        if not short:
            log(f"replay: recording complete after {time.monotonic() - t0:.1f} s of draining")
            return []
        now = time.monotonic()
        if (seen := _progress(got, expected)) != last:
            last, last_change = seen, now
        why = _check_alive(children, logs)
        if why:
            return [why]
        if now - t0 > DRAIN_TIMEOUT or now - last_change > STALL_TIMEOUT:
            return [f"gave up waiting after {now - t0:.0f} s: still missing "
                    + ", ".join(f"{t} {n}" for t, n in short.items())]
        time.sleep(0.25)

