"""Launch-style fault tests: real processes, real DDS on loopback, each printing its
figures. The L7 bag used here is a RECONSTRUCTION from published peaks, not the original
recording."""

import os
import resource
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from test.ros.harness import ROOT, Collector  # sets the isolated domain first

rclpy = pytest.importorskip("rclpy")
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from atb_neck_ros import bagio, config  # noqa: E402
from atb_neck_ros.analysis.evaluation.runs import run  # noqa: E402
from atb_neck_ros.bagio import recover  # noqa: E402
from atb_neck_ros.messages import INPUT_TOPICS, PREDICTED_TOPICS  # noqa: E402
from atb_neck_ros.ros.replay import expected_counts  # noqa: E402
from test.ros.test_node import ros  # noqa: E402,F401  (the launch-test fixture)

BAG = ROOT / "bags" / "l7_drop_10g"
CFG = ROOT / "config" / "l7_slip.yaml"         # drive /chest/imu
PY = sys.executable


def _cli(*args, limit_bytes=None, timeout=120):
    """atb-neck as a process; ``limit_bytes``: RLIMIT_FSIZE, a full disk (Python ignores
    SIGXFSZ, so a write past it fails with EFBIG like ENOSPC)."""
    def pre():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return subprocess.run([PY, "-m", "atb_neck_ros.cli", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          preexec_fn=pre if limit_bytes else None)


def _one_error_line(p):
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2, (p.returncode, p.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("atb-neck: error: "), p.stderr
    return lines[0]


def _stamps(msgs):
    return np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in msgs])


# --- crash-safe recording -------------------------------------------------------------------

def test_recorder_sigkilled_after_a_pass_loses_nothing_of_it(ros, tmp_path):
    node, procs = ros
    col = Collector(node, {"/predicted/head/imu": Imu})
    out = tmp_path / "rec"
    topics = list(PREDICTED_TOPICS) + [t for t in INPUT_TOPICS]
    procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", CFG)
    rec = procs.start("-m", "atb_neck_ros.cli", "record", "-o", out, *topics)
    assert col.spin_until(lambda: (out / "metadata.yaml").exists() and
                          node.count_publishers("/predicted/head/imu") > 0, 30)
    play = procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--wait-timeout", "30",
                       "--wait-for", "/chest/imu=2", "/seat/imu=1", "/head/imu=1",
                       "/head/position=1", "/chest/position=1")
    n = len(bagio.read_bag(BAG).get("/chest/imu"))
    assert col.spin_until(lambda: len(col.msgs["/predicted/head/imu"]) >= n, 300)  # pass done
    assert play.wait(60) == 0
    time.sleep(1.0)
    t_kill = time.time_ns()
    rec.send_signal(signal.SIGKILL)
    rec.wait(10)
    assert recover.damage(out), "a SIGKILLed recorder cannot have closed its bag"
    p = _cli("reindex", out)
    print(p.stdout.strip())
    assert p.returncode == 0, p.stderr
    got = bagio.read_bag(out, keep_raw=True)
    src = bagio.read_bag(BAG)
    counts = {t: len(got.series[t]) if t in got.series else 0 for t in topics}
    last = max(ns for items in got.raw.values() for ns, _ in items)   # log time = receipt
    lag = (t_kill - last) * 1e-9
    print("recovered after SIGKILL 1 s after the pass: " +
          ", ".join(f"{t} {c}" for t, c in counts.items()) +
          f"; last message received {lag:.2f} s before the kill")
    for t in INPUT_TOPICS:                        # a prefix of each topic, no hole in it
        assert np.array_equal(got.get(t).t, src.get(t).t[:counts[t]]), t
    if lag > 0.5 + FLUSH_SLACK:                   # the recorder was idle: it had everything
        assert all(counts[t] == len(src.get(t)) for t in INPUT_TOPICS), counts
        assert all(counts[t] == n for t in PREDICTED_TOPICS), counts
    else:             # a busy machine: still draining its queue when killed, lost ≤ 0.5 s
        assert lag <= 0.5 + FLUSH_SLACK


FLUSH_SLACK = 0.1     # s: the recorder's loop wakes every 10 ms; a chunk write is not instant


def test_disk_errors_are_one_line_and_leave_no_valid_looking_bag(ros, tmp_path):
    _, procs = ros
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    # unwritable output directory (a file where a directory must be; root can write 0o500)
    line = _one_error_line(_cli("simulate", BAG, "--config", CFG, "-o", blocker / "out"))
    print("simulate, unwritable:", line)
    line = _one_error_line(_cli("record", "-o", blocker / "rec", "--all", timeout=60))
    print("record, unwritable:", line)
    # disk full while simulate writes: nothing left, not even a temporary directory
    before = set(tmp_path.iterdir())
    line = _one_error_line(_cli("simulate", BAG, "--config", CFG, "-o", tmp_path / "sim",
                                limit_bytes=200_000))
    print("simulate, disk full:", line)
    assert set(tmp_path.iterdir()) == before
    # disk full while record writes: one line, and what is on disk reads as a damaged recording
    out = tmp_path / "rec"
    play = procs.start("-m", "atb_neck_ros.cli", "play", BAG, "--loop")

    def pre():
        resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, 100_000))
    rec = subprocess.Popen([PY, "-m", "atb_neck_ros.cli", "record", "-o", str(out), "--all"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           preexec_fn=pre, start_new_session=True)
    try:
        _, err = rec.communicate(timeout=60)
    finally:
        if rec.poll() is None:
            rec.kill()
        procs.sigint(play, 5)
    line = _one_error_line(subprocess.CompletedProcess(rec.args, rec.returncode, "", err))
    print("record, disk full:", line)
    assert "reindex" in line
    assert recover.damage(out) is not None        # never presented as a closed, valid bag


# --- the node survives its inputs -----------------------------------------------------------

def test_player_killed_and_restarted_second_pass_equals_a_clean_one(ros):
    node, procs = ros
    col = Collector(node, {"/predicted/head/imu": Imu, "/diagnostics": DiagnosticArray})
    procs.start("-m", "atb_neck_ros.ros.node", "--ros-args", "--params-file", CFG)
    assert col.spin_until(lambda: node.count_publishers("/predicted/head/imu") > 0, 30)
    args = ("-m", "atb_neck_ros.cli", "play", BAG, "--topics", "/chest/imu", "--wait-timeout",
            "30", "--wait-for", "/chest/imu=1")
    first = procs.start(*args, "--rate", "0.2")       # a 4.5 s pass, to be killed in
    assert col.spin_until(lambda: len(col.msgs["/predicted/head/imu"]) >= 200, 300)
    first.send_signal(signal.SIGKILL)                 # mid-pass
    first.wait(10)
    time.sleep(1.0)
    procs.start(*args)
    n = len(bagio.read_bag(BAG).get("/chest/imu"))

    def second():
        t = _stamps(col.msgs["/predicted/head/imu"])
        back = np.flatnonzero(np.diff(t) < 0)
        return col.msgs["/predicted/head/imu"][back[0] + 1:] if back.size else []
    assert col.spin_until(lambda: len(second()) >= n, 300)
    col.spin_until(lambda: False, 1.0)
    got = np.array([m.linear_acceleration.z for m in second()])
    clean = run(config.load(CFG), BAG).result.head_fz
    diag = {kv.key: kv.value for kv in col.msgs["/diagnostics"][-1].status[0].values}
    first_pass = len(col.msgs["/predicted/head/imu"]) - len(got)
    print(f"first pass killed after {first_pass} outputs; second pass {len(got)} outputs, max "
          f"|error| vs a clean pass {np.max(np.abs(got - clean)):.2e} m/s²; resets_backwards "
          f"{diag['resets_backwards']}")
    assert 0 < first_pass < n                        # the first pass was cut short
    assert len(got) == n and int(diag["resets_backwards"]) == 1
    assert np.max(np.abs(got - clean)) < 1e-9


def test_two_drive_publishers_are_an_error_on_diagnostics(ros):
    node, procs = ros
    col = Collector(node, {"/diagnostics": DiagnosticArray})
    procs.start("-m", "atb_neck_ros.ros.node")
    other = rclpy.create_node("second_drive")
    try:
        node.create_publisher(Imu, "/seat/imu", 10)
        pub2 = other.create_publisher(Imu, "/seat/imu", 10)

        def conflict():
            sts = [m.status[0] for m in col.msgs["/diagnostics"][-3:]]
            return [s for s in sts if s.level == DiagnosticStatus.ERROR and
                    "publishers" in s.message]
        assert col.spin_until(lambda: bool(conflict()), 30)
        print(f"/diagnostics ERROR: {conflict()[-1].message}")

        def named():     # node names are discovered after endpoints; the node asks again
            msg = conflict()[-1].message if conflict() else ""
            return "/atb_neck_test_subscriber" in msg and "/second_drive" in msg
        assert col.spin_until(named, 10), conflict()[-1].message
        other.destroy_publisher(pub2)
        n = len(col.msgs["/diagnostics"])
        assert col.spin_until(lambda: len(col.msgs["/diagnostics"]) > n + 3 and
                              not conflict(), 30)                    # and it clears
    finally:
        other.destroy_node()


# --- replay: lossless or says what it lost; nothing left running -----------------------------

def _children(pid):
    kids = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                kids.append(int(d))
    return kids


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("how", ["SIGTERM", "SIGINT", "SIGKILL", "child crash"])
def test_replay_leaves_nothing_running(tmp_path, how):
    p = subprocess.Popen([PY, "-m", "atb_neck_ros.cli", "replay", BAG, "--config", CFG, "-o",
                          tmp_path / "rec"], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        end = time.monotonic() + 60
        kids = []
        while time.monotonic() < end and len(kids) < 3:     # node, recorder, player
            time.sleep(0.2)
            kids = _children(p.pid)
        assert len(kids) == 3, kids
        if how == "child crash":
            os.kill(kids[0], signal.SIGKILL)                 # the node
        else:
            os.kill(p.pid, getattr(signal, how))
        code = p.wait(60)
        end = time.monotonic() + 20
        while time.monotonic() < end and any(_alive(k) for k in kids):
            time.sleep(0.2)
        left = [k for k in kids if _alive(k)]
        out = p.stdout.read()
        print(f"replay {how}: exit {code}; children {kids}, still running: {left}")
        assert not left
        assert code != 0
        if how == "child crash":
            assert "node exited early" in out, out[-2000:]
    finally:
        if p.poll() is None:
            p.kill()
        for k in _children(p.pid):
            os.kill(k, signal.SIGKILL)


HOG = "import time\nend = time.time() + {t}\nwhile time.time() < end:\n    pass\n"

# replay with its player replaced: "publish" plays the bag, then hangs as a player does whose
# reliable writer is never acknowledged (one replay in five under a saturated CPU waited 400 s
# there); "silent" hangs without publishing, and its replay's bounds are shortened to keep it
# quick (a player starting on a loaded machine needs the real ones).
HANGING_PLAYER = """
import sys
from atb_neck_ros.ros import replay as r
mode, real_start = sys.argv[1], r.start
def start(args, env, log_path):
    if args[1:4] == ["-m", "atb_neck_ros.cli", "play"]:
        code = ("import sys, time\\n" + ("from atb_neck_ros.cli import main\\n"
                "main(sys.argv[1:])\\n" if mode == "publish" else "") + "time.sleep(1000)\\n")
        args = [args[0], "-c", code, "play", *args[4:]]
    return real_start(args, env, log_path)
r.start = start
if mode == "silent":        # nothing will come: judge the stall soon (publish keeps the bounds)
    r.PLAY_BOUND, r.STALL_TIMEOUT = 2.0, 3.0
from atb_neck_ros.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("mode", ["publish", "silent"])
def test_replay_does_not_wait_on_a_player_that_never_ends(tmp_path, mode):
    """A player that never exits: once the recording holds every expected message the replay
    stops it and is complete (exit 0); when nothing more is recorded, it says what is missing
    (exit 3) — bounded either way, never the player's 600 s acknowledgement wait."""
    t0 = time.monotonic()
    p = subprocess.run([PY, "-c", HANGING_PLAYER, mode, "replay", BAG, "--config", CFG, "-o",
                        tmp_path / "rec"], cwd=ROOT, capture_output=True, text=True,
                       timeout=150)
    print(f"{mode}: exit {p.returncode} after {time.monotonic() - t0:.1f} s")
    if mode == "publish":
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
        assert "WARN" not in p.stdout
        expected = expected_counts(BAG, config.load(CFG).drive_topic)
        got = bagio.read_bag(tmp_path / "rec")
        assert {t: len(got.series[t]) for t in expected} == expected
    else:
        assert p.returncode == 3, p.stdout[-3000:] + p.stderr[-2000:]
        assert "WARN: the player was still running after" in p.stdout, p.stdout[-3000:]
        assert "messages missing from the recording" in p.stdout


def test_replay_under_a_saturated_cpu_is_complete_or_says_so(tmp_path):
    """5 replays with a CPU-bound process on every core: each is complete (exit 0), or
    reports its loss (WARN lines, exit 3) — never a silent short recording."""
    expected = expected_counts(BAG, config.load(CFG).drive_topic)
    hogs = [subprocess.Popen([PY, "-c", HOG.format(t=900)]) for _ in range(os.cpu_count() or 2)]
    figures = []
    try:
        for k in range(5):
            out = tmp_path / f"rec{k}"
            p = subprocess.run([PY, "-m", "atb_neck_ros.cli", "replay", BAG, "--config", CFG,
                                "-o", out], cwd=ROOT, capture_output=True, text=True,
                               timeout=400)
            got = bagio.read_bag(out)
            counts = {t: len(got.series[t]) if t in got.series else 0 for t in expected}
            short = {t: expected[t] - c for t, c in counts.items() if c < expected[t]}
            figures.append((p.returncode, short))
            print(f"run {k + 1}: exit {p.returncode}, "
                  f"{'complete' if not short else f'missing {short}'}")
            if short:
                assert p.returncode == 3, p.stdout[-3000:]
                for t in short:
                    assert f"WARN: {t}: {short[t]} messages missing" in p.stdout, p.stdout
            else:
                assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
                assert "WARN" not in p.stdout
    finally:
        for h in hogs:
            h.kill()
            h.wait()
