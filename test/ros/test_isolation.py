"""The DDS boundary helpers: loopback unless the user chose, private domains, no orphans."""

import os
import signal
import subprocess
import sys
import time

from atb_neck_ros.ros import isolation
from test.ros.test_faults import _alive


def test_loopback_by_default_but_the_users_range_wins():
    assert isolation.loopback_default({})[isolation.RANGE_VAR] == "LOCALHOST"
    assert isolation.loopback_default({isolation.RANGE_VAR: "SUBNET"})[isolation.RANGE_VAR] \
        == "SUBNET"
    env = isolation.child_env(137)
    assert env[isolation.DOMAIN_VAR] == "137" and env[isolation.RANGE_VAR]


def test_private_domains_are_not_shared():
    a, b = isolation.private_domain(), isolation.private_domain()
    assert a != b and 100 <= a <= 199 and 100 <= b <= 199
    p = subprocess.run([sys.executable, "-c", "from atb_neck_ros.ros import isolation\n"
                        f"for d in ({a}, {b}):\n"
                        "    try:\n"
                        "        print(isolation.private_domain(d, d))\n"
                        "    except RuntimeError:\n"
                        "        print('held')\n"], capture_output=True, text=True)
    assert p.stdout.split() == ["held", "held"], (p.stdout, p.stderr)   # held by this one


def test_child_dies_with_its_parent():
    """A parent that is SIGKILLed (no cleanup at all) still takes its child with it."""
    parent = subprocess.Popen([sys.executable, "-c",
                               "import sys, time\nfrom atb_neck_ros.ros import isolation\n"
                               "p = isolation.start([sys.executable, '-c', "
                               "'import time; time.sleep(60)'], None, stdout=None)\n"
                               "print(p.pid, flush=True)\ntime.sleep(60)\n"],
                              stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    parent.send_signal(signal.SIGKILL)
    parent.wait(10)
    end = time.monotonic() + 10
    while time.monotonic() < end and _alive(child):
        time.sleep(0.1)
    assert not _alive(child)



def test_the_test_domain_is_one_per_process_and_held():
    """Concurrent test runs, and the xdist workers of one, each get their own domain."""
    from atb_neck_ros import testing
    d = testing.pick_domain()
    assert d == testing.pick_domain()
    if os.environ.get("ATB_NECK_TEST_DOMAIN"):
        return                                   # the user's choice, not a held lock
    assert 120 <= d <= 199
    p = subprocess.run([sys.executable, "-c", "from atb_neck_ros import testing\n"
                        "print(testing.pick_domain())"], capture_output=True, text=True)
    assert p.returncode == 0 and int(p.stdout) != d, (p.stdout, p.stderr)
