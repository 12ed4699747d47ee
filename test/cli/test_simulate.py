import json

import numpy as np
import pytest

from atb_neck_ros import bagio
from atb_neck_ros.model import G, ModelSpec, build, simulate
from test.atb import cli as _cli
from test.conftest import SLIP, haversine_drive

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


@pytest.fixture
def drive_bag(tmp_path):
    t, f = haversine_drive(seated_until=0.05)
    path = tmp_path / "in"
    bagio.write_sensor_bag(path, {"/chest/imu": (t, f, None, "chest")},
                           custom={"test_time_zero_ns": str(int(0.1e9))})
    return path, t, f


@pytest.mark.readme("atb-neck simulate")
def test_simulate_writes_predicted_topics_and_json(drive_bag, tmp_path):
    path, t, f = drive_bag
    out = tmp_path / "out"
    p = _cli("simulate", path, "--config", ROOT / "config/l7_slip.yaml", "-o", out, "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    bag = bagio.read_bag(out)
    for topic in ("/predicted/head/imu", "/predicted/neck/joint_states",
                  "/predicted/neck/load", "/predicted/injury/margin", "/chest/imu"):
        assert len(bag.get(topic)) == len(t)
    assert np.allclose(bag.get("/predicted/head/imu").t, t, atol=1e-9)
    expected = simulate(build(ModelSpec(SLIP)), t, f)
    got = bag.get("/predicted/head/imu").values["lin"][:, 2]
    assert np.allclose(got, expected.head_fz, rtol=0, atol=1e-9)
    assert s["head_fz_peak"]["G"] == pytest.approx(expected.head_fz.max() / G)
    assert s["time_reference"] == "impact"
    assert s["max_compression"]["m"] == pytest.approx(expected.slip.max())
    # the mcap library opens it too
    from mcap.reader import make_reader
    with open(next(out.glob("*.mcap")), "rb") as fh:
        n = sum(1 for _ in make_reader(fh).iter_messages())
    assert n == 5 * len(t) + 600 // 20          # + predicted/body at 50 Hz (model/figure.py)


def test_missing_drive_topic_lists_present(drive_bag, tmp_path):
    path, _, _ = drive_bag
    p = _cli("simulate", path, "--config", ROOT / "config/l7_slip.yaml", "--drive", "/seat/imu",
             "-o", tmp_path / "o")
    assert p.returncode == 2
    assert "/seat/imu" in p.stderr and "/chest/imu" in p.stderr and "Traceback" not in p.stderr


def test_truncated_and_not_a_bag(drive_bag, tmp_path):
    path, _, _ = drive_bag
    mcap = next(path.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    p = _cli("simulate", path, "--config", ROOT / "config/l7_slip.yaml", "-o", tmp_path / "o")
    assert p.returncode == 2 and str(path) in p.stderr and "Traceback" not in p.stderr
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not a bag at all")
    p = _cli("simulate", junk, "--config", ROOT / "config/l7_slip.yaml", "-o", tmp_path / "o2")
    assert p.returncode == 2 and "junk.mcap" in p.stderr


def test_nan_and_backwards_samples(tmp_path):
    t, f = haversine_drive(seated_until=0.05)
    f2 = f.copy()
    f2[100] = np.nan                                   # one isolated NaN: skipped and counted
    bagio.write_sensor_bag(tmp_path / "a", {"/chest/imu": (t, f2, None, "chest")})
    bag = bagio.read_bag(tmp_path / "a")
    assert bag.get("/chest/imu").skipped == 1
    f3 = f.copy()
    f3[::3] = np.nan                                   # systematic: refused with a sentence
    bagio.write_sensor_bag(tmp_path / "b", {"/chest/imu": (t, f3, None, "chest")})
    with pytest.raises(bagio.UserError, match="NaN"):
        bagio.read_bag(tmp_path / "b")
    t4 = t.copy()
    t4[200:260] = t4[200:260][::-1]                    # stamps backwards, log time in order
    with bagio.BagWriter(tmp_path / "c") as w:
        for k, (tk, fk) in enumerate(zip(t4, f)):
            w.write("/chest/imu", "sensor_msgs/msg/Imu", int(t[k] * 1e9),
                    bagio.imu_msg(tk, "chest", fk))
    with pytest.raises(bagio.UserError, match="backwards"):
        bagio.read_bag(tmp_path / "c")
