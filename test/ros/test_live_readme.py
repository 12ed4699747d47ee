"""The README's live section, run as written (real processes, an isolated domain on loopback,
`watch` piped): the error of a full pass falls after the effect is switched on, a refused value
exits 2 with the node's reason, every long-running process exits 0 on SIGINT; then the session's
recording, analysed without a config, splits at the change and the passes after it score lower.
"""

import os
import re
import shlex
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from test.ros.harness import DOMAIN, ROOT, Procs  # sets the isolated domain first

pytest.importorskip("rclpy")
from atb_neck_ros.analysis.recordings.recording import read_passes, scores  # noqa: E402
from test import docs  # noqa: E402

TITLE = "Live: add an effect while the bag loops and watch the error fall"
LONG = ("run", "record", "play", "watch")        # run until Ctrl-C
FULL_PASS = 300          # scored samples of a pass that covers the pulse (L7: ~590 at 1 kHz)
CATCH_UP = 600.0         # s for the recorder to hold what the node had done (a loaded machine)


def readme_commands(title):
    return [c for c in docs.section_commands(title, comments=True) if c.startswith("atb-neck ")]


def _argv(line, out):
    cmd = re.sub(r"\s+#.*$", "", line).replace("out/", f"{out}/")
    exe = Path(sys.executable).with_name("atb-neck")
    head = [str(exe)] if exe.exists() else [sys.executable, "-m", "atb_neck_ros.cli"]
    return head + shlex.split(cmd)[1:]


class Lines:
    """Lines of a child's stdout, collected by a thread."""

    def __init__(self, proc):
        self.lines = []
        threading.Thread(target=self._read, args=(proc,), daemon=True).start()

    def _read(self, proc):
        for ln in proc.stdout:
            self.lines.append(ln.rstrip("\n"))

    def wait(self, cond, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            hit = [ln for ln in list(self.lines) if cond(ln)]
            if hit:
                return hit
            time.sleep(0.1)
        return []


PROBE = ("import rclpy, time; rclpy.init(); n = rclpy.create_node('atb_neck_probe'); "
         "time.sleep(1.5); rclpy.spin_once(n, timeout_sec=0.1); print(len([t for t, _ in "
         "n.get_topic_names_and_types() if t not in ('/rosout', '/parameter_events')]))")


def _quiet_domain():
    """The harness's domain, or the next one with nothing on it: on a shared machine another
    session's player on the same domain would interleave its messages with ours."""
    for k in range(8):
        d = 120 + (DOMAIN - 120 + 7 * k) % 80
        env = {**os.environ, "ROS_DOMAIN_ID": str(d)}
        out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                             text=True, timeout=30).stdout.strip()
        if out == "0":
            return env
    pytest.skip("no quiet DDS domain found")


def _node_received(env, timeout=30.0):
    """The drive samples the node has received so far (its /diagnostics, read on ``env``'s
    domain by a probe in this process)."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from atb_neck_ros import diagnostics as diag
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("atb_neck_live_probe", context=ctx)
    got = []
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: got.extend(
        int(kv.value) for st in m.status if st.name.endswith(diag.STATUS_SUFFIX)
        for kv in st.values if kv.key == diag.SAMPLES_RECEIVED), 10)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        end = time.monotonic() + timeout
        while not got and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
    finally:
        node.destroy_node()
        ctx.try_shutdown()
    assert got, f"no /diagnostics from the node in {timeout:.0f} s"
    return got[-1]


def _recorded(bag, topic):
    """Messages on ``topic`` the running recorder has written (its metadata.yaml, refreshed
    twice a second)."""
    import yaml
    try:
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, TypeError, KeyError):
        return 0
    return sum(int(t["message_count"]) for t in info["topics_with_message_count"] or ()
               if t["topic_metadata"]["name"] == topic)


def _wait_recorded(bag, topic, n, timeout):
    """Wait until the recording holds ``n`` messages on ``topic``: a recorder on a loaded
    machine runs seconds behind the node (it takes every message of every topic), and what
    it has not taken when the player stops is lost."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and _recorded(bag, topic) < n:
        time.sleep(0.5)
    got = _recorded(bag, topic)
    assert got >= n, (f"the recorder holds {got} of the {n} {topic} messages the node had "
                      f"published {timeout:.0f} s earlier (machine overloaded?)")


def _fields(line):
    return dict(kv.split("=", 1) for kv in line.split() if "=" in kv)


def _full_previous(line):
    f = _fields(line)
    return f.get("previous_pass_samples", "0").isdigit() and \
        int(f["previous_pass_samples"]) >= FULL_PASS and f.get("previous_pass") != "n/a"


@pytest.mark.readme("atb-neck param", "atb-neck watch")
def test_readme_live_section_as_written(tmp_path):
    cmds = readme_commands(TITLE)
    verbs = [shlex.split(c, comments=True)[1] for c in cmds]
    assert verbs[:4] == list(LONG) and "set" in " ".join(cmds) and verbs[-2:] == ["compare",
                                                                                  "report"]
    procs, long = Procs(), {}
    env = _quiet_domain()
    try:
        for c in cmds[:4]:
            verb = shlex.split(c, comments=True)[1]
            p = subprocess.Popen(_argv(c, tmp_path), cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, start_new_session=True)
            procs.procs.append(p)
            long[verb] = (p, Lines(p))
            time.sleep(2.0 if verb == "run" else 1.0)       # the node up before the recorder
        watch = long["watch"][1]
        before = watch.wait(_full_previous, 90)
        assert before, "no full pass seen:\n" + "\n".join(watch.lines[-5:])
        b = _fields(before[-1])
        assert "slip_quadratic_damping" not in b["effects"]
        n_before = len(watch.lines)
        for c in cmds[4:-2]:                                  # param list / get / set
            p = subprocess.run(_argv(c, tmp_path), cwd=ROOT, env=env, capture_output=True,
                               text=True, timeout=60)
            want = 2 if "exit 2" in c else 0
            assert p.returncode == want, (c, p.stdout, p.stderr)
            if want == 2:
                line, = p.stderr.strip().splitlines()
                assert line.startswith("atb-neck: error:") and "outside" in line, line
        assert "effects.slip_quadratic_damping.c2" in subprocess.run(
            _argv(cmds[4], tmp_path), cwd=ROOT, env=env, capture_output=True, text=True).stdout

        def fallen(line):
            f = _fields(line)
            return watch.lines.index(line) > n_before and _full_previous(line) and \
                "slip_quadratic_damping" in f["effects"] and \
                float(f["previous_pass"]) < 0.5 * float(b["previous_pass"]) and \
                float(f["previous_pass_G"]) < 0.5 * float(b["previous_pass_G"])
        after = watch.wait(fallen, 120)
        assert after, (b, watch.lines[-3:])
        print("before:", before[-1], "\nafter:", after[-1])
        # the recording must hold another full loop after the pass that showed the fall (the
        # one the change landed in may be partial): the node's count now plus a loop, which
        # the recorder may reach well after the node does (wall time says nothing here)
        loop = _recorded(docs.ROOT / "bags" / "l7_drop_10g", "/seat/imu")
        _wait_recorded(tmp_path / "live_session", "/predicted/head/imu",
                       _node_received(env) + loop, CATCH_UP)
        for verb in ("play", "record", "watch", "run"):      # Ctrl-C in each terminal
            p = long[verb][0]
            assert procs.sigint(p, 10.0) == 0, (verb, "\n".join(long[verb][1].lines[-10:]))
    finally:
        procs.stop_all()
    for c in cmds[-2:]:                  # the recording, no config (~20 passes: minutes on a
        p = subprocess.run(_argv(c, tmp_path), cwd=ROOT, capture_output=True, text=True,
                           timeout=900)  # loaded machine, where the session also runs longer)
        assert p.returncode == 0, (c, p.stderr[-2000:])
    rows = scores(read_passes(tmp_path / "live_session"))
    # passes after the change carry it (the pass it landed in may never reach onset when the
    # node drops samples on a loaded machine, and is then not listed)
    changed = [r for r in rows if r["model"] > rows[0]["model"]]
    assert changed and "slip_quadratic_damping.enabled=True" in changed[0]["change"]
    assert "slip_quadratic_damping" in changed[0]["effects"]
    assert "slip_quadratic_damping" not in rows[0]["effects"]

    def best_covered(model):
        """The combined error / noise of the pass of ``model`` with the most samples the
        node stepped (on a loaded machine the node and the recorder may drop some)."""
        ok = [r for r in rows if r["model"] == model and r["combined_over_noise"] is not None]
        assert ok, (f"no pass of model {model} covers onset with its quiet segment: the node "
                    f"dropped {sum(r['dropped'] for r in rows)} drive samples and the recorder "
                    f"lost {sum(r['lost'] for r in rows)} measured ones (machine overloaded?)")
        return max(ok, key=lambda r: r["samples"] - r["lost"])["combined_over_noise"]
    first, second = best_covered(0), best_covered(changed[0]["model"])
    assert second < 0.5 * first, (first, second)
    html = (tmp_path / "live_session.html").read_text()
    assert "Pass 1:" in html and "slip_quadratic_damping.enabled=True" in html
