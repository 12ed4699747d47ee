"""`atb-neck import`: round trips through each format, written by the format's own library
(nptdms TdmsWriter, pyisomme) or as a CSV fixture made here, checked against the truth the
record was made from: REP-103 specific force. The lab side of each record is built by the
definitions (SAE J211: negate y and z; gravity removed: subtract the 1 G up-vector in the
sensor's frame; units), the import has to undo them."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import bagio
from atb_neck_ros.errors import UserError
from atb_neck_ros.importers import import_record
from atb_neck_ros.model import G
from atb_neck_ros.synth.pulses import bump, drop_pulse
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
T_PRE = 0.295              # s of record before T0 (seated 0.15 s, then free fall)


def truth(t):
    """REP-103 specific force / rates of a 10 G drop, t from T0 (s): seat, head lin, head
    pitch rate (rad/s) with its analytic angle (rad)."""
    seat = drop_pulse(t + T_PRE, T_PRE, 10.0, 0.06, 0.12, 0.15)
    head_z = drop_pulse(t + T_PRE, T_PRE + 0.005, 14.0, 0.07, 0.12, 0.15)
    head_x = bump(t, 0.06, 0.08, 2.0 * G)
    amp, t1, w = 0.06, 0.02, 0.16                       # rad, s, s
    x = np.clip((t - t1) / w, 0.0, 1.0)
    phi = amp * np.sin(np.pi * x) ** 2
    rate = np.where((t > t1) & (t < t1 + w), amp * np.pi / w * np.sin(2 * np.pi * x), 0.0)
    return {"seat": np.c_[0 * t, 0 * t, seat], "head": np.c_[head_x, 0.3 * head_x, head_z],
            "rate": rate, "phi": phi}


def lab_channels(t, removed=True):
    """What a lab writes for :func:`truth`: SAE J211 axes, G, deg/s, gravity removed."""
    tr = truth(t)
    seat, head = tr["seat"].copy(), tr["head"].copy()
    if removed:
        seat[:, 2] -= G
        phi = tr["phi"]
        head -= np.c_[-G * np.sin(phi), 0 * phi, G * np.cos(phi)]
    j211 = np.array([1.0, -1.0, -1.0])
    return {"seat": seat * j211 / G, "head": head * j211 / G,
            "rate_dps": -np.degrees(tr["rate"])}


def _head_and_seat(bag_path):
    b = bagio.read_bag(bag_path)
    return b, b.get("/seat/imu"), b.get("/head/imu")


def _assert_matches_truth(bag_path, rel=0.005):
    b, seat, head = _head_and_seat(bag_path)
    t = seat.t - b.t_zero
    tr = truth(t)
    peak = 11 * G
    assert np.max(np.abs(seat.values["lin"] - tr["seat"])) < rel * peak
    assert np.max(np.abs(head.values["lin"] - tr["head"])) < rel * 15 * G
    assert np.max(np.abs(head.values["ang"][:, 1] - tr["rate"])) < rel * 1.2


# --- CSV ------------------------------------------------------------------------------------

def _write_csv(path, cols):
    names = list(cols)
    rows = np.c_[tuple(cols[n] for n in names)]
    path.write_text(",".join(names) + "\n" + "\n".join(",".join(f"{v:.9g}" for v in r)
                                                        for r in rows) + "\n")


def _csv_map(path, extra=()):
    chans = [{"source": "seat_z", "topic": "/seat/imu", "field": "linear_acceleration.z",
              "unit": "g"},
             {"source": "head_x", "topic": "/head/imu", "field": "linear_acceleration.x",
              "unit": "g"},
             {"source": "head_y", "topic": "/head/imu", "field": "linear_acceleration.y",
              "unit": "g"}, *extra]
    path.write_text(yaml.safe_dump({"axes": "sae_j211", "time_column": "t", "channels": chans}))
    return path


@pytest.mark.parametrize("removed", [False, True])
def test_csv_static_1g_signs_and_gravity(tmp_path, removed):
    """At rest upright: a J211 accelerometer reads −1 G on z with gravity included, 0 with
    it removed; both must import as +1 G up (REP-145). Head forward stays forward, right
    becomes −left."""
    t = np.arange(0.0, 0.2, 1e-3)
    seat_z = np.full_like(t, 0.0 if removed else -1.0)
    _write_csv(tmp_path / "rest.csv", {"t": t, "seat_z": seat_z, "head_x": 0.1 + 0 * t,
                                       "head_y": 0.2 + 0 * t})
    p = _cli("import", tmp_path / "rest.csv", "--map", _csv_map(tmp_path / "map.yaml"),
             "-o", tmp_path / "bag")
    assert p.returncode == 0, p.stderr
    b, seat, head = _head_and_seat(tmp_path / "bag")
    assert seat.values["lin"][:, 2] == pytest.approx(np.full(len(t), G))
    assert head.values["lin"][:, 0] == pytest.approx(0.1 * G + (0 if removed else 0))
    assert head.values["lin"][:, 1] == pytest.approx(-0.2 * G)
    assert b.custom["gravity"] == ("removed" if removed else "included")
    assert b.custom["source"].endswith("rest.csv") and b.custom["map"].endswith("map.yaml")
    assert "test_time_zero_ns" not in b.custom           # a CSV from 0 s does not say
    assert "gravity" in p.stdout and "bag" in p.stdout


def test_csv_drop_with_time_zero_and_rate(tmp_path):
    t = np.arange(-T_PRE, 0.5, 2e-4)                 # 5 kHz, pre-trigger samples
    lab = lab_channels(t)
    cols = {"t": t * 1e3, "seat_z": lab["seat"][:, 2], "head_x": lab["head"][:, 0],
            "head_y": lab["head"][:, 1], "head_z": lab["head"][:, 2], "q": lab["rate_dps"]}
    _write_csv(tmp_path / "drop.csv", cols)
    m = _csv_map(tmp_path / "map.yaml", [
        {"source": "head_z", "topic": "/head/imu", "field": "linear_acceleration.z", "unit": "g"},
        {"source": "q", "topic": "/head/imu", "field": "angular_velocity.y", "unit": "deg/s"}])
    doc = yaml.safe_load(m.read_text())
    doc["time_unit"] = "ms"
    m.write_text(yaml.safe_dump(doc))
    s = import_record(tmp_path / "drop.csv", tmp_path / "bag", m, rate_hz=1000.0)
    assert s["gravity"] == "removed" and s["rate_hz"] == "1000"
    assert int(s["test_time_zero_ns"]) == pytest.approx(T_PRE * 1e9, abs=1)
    _assert_matches_truth(tmp_path / "bag")


# --- TDMS (nptdms writes) -------------------------------------------------------------------

def test_tdms_round_trip_mixed_rates(tmp_path):
    from nptdms import ChannelObject, TdmsWriter
    t_seat = np.arange(-T_PRE, 0.5, 1e-4)            # 10 kHz
    t_head = np.arange(-T_PRE, 0.5, 5e-4)            # 2 kHz
    ls, lh = lab_channels(t_seat), lab_channels(t_head)

    def ch(group, name, y, dt, unit):
        return ChannelObject(group, name, y, properties={
            "wf_start_offset": -T_PRE, "wf_increment": dt, "unit_string": unit})
    with TdmsWriter(tmp_path / "drop.tdms") as w:
        w.write_segment([ch("Seat", "AccZ", ls["seat"][:, 2], 1e-4, "g"),
                         ch("Head", "AccX", lh["head"][:, 0], 5e-4, "g"),
                         ch("Head", "AccY", lh["head"][:, 1], 5e-4, "g"),
                         ch("Head", "AccZ", lh["head"][:, 2], 5e-4, "g"),
                         ch("Head", "RateY", lh["rate_dps"], 5e-4, "deg/s")])
    chans = [{"source": f"{g}/{c}", "topic": f"/{g.lower()}/imu", "field": f}
             for g, c, f in (("Seat", "AccZ", "linear_acceleration.z"),
                             ("Head", "AccX", "linear_acceleration.x"),
                             ("Head", "AccY", "linear_acceleration.y"),
                             ("Head", "AccZ", "linear_acceleration.z"),
                             ("Head", "RateY", "angular_velocity.y"))]
    (tmp_path / "map.yaml").write_text(yaml.safe_dump({"axes": "sae_j211", "channels": chans}))
    s = import_record(tmp_path / "drop.tdms", tmp_path / "bag", tmp_path / "map.yaml",
                      rate_hz=1000.0)
    assert s["format"] == "tdms" and s["gravity"] == "removed"
    assert any("resampled to 1000 Hz" in d for d in s["decisions"])
    assert int(s["test_time_zero_ns"]) == pytest.approx(T_PRE * 1e9, abs=1)
    _assert_matches_truth(tmp_path / "bag")


# --- ISO-MME (pyisomme writes) --------------------------------------------------------------

def write_isomme(path, t, channels, test_number="T0001"):
    """channels: code -> (values, unit) on the time axis ``t`` (s from T0)."""
    import pandas as pd
    from pyisomme import Channel, Isomme
    dt = float(np.median(np.diff(t)))
    chs = [Channel(code, pd.DataFrame(np.asarray(y, float), index=t), unit=unit,
                   info=[("Reference channel", "implicit"), ("Time of first sample", float(t[0])),
                         ("Sampling interval", dt)])
           for code, (y, unit) in channels.items()]
    Isomme(test_number=test_number, channels=chs,
           test_info=[("Data format edition number", 1.6)]).write(path)


def test_isomme_round_trip_without_a_map(tmp_path):
    t = np.arange(-T_PRE, 0.5, 1e-3)
    lab = lab_channels(t)
    mask_mm = 40.0 * bump(t, 0.09, 0.12, 1.0)                # mask moves down 40 mm (J211 +z)
    chans = {f"11HEAD0000H3AC{a}A": (lab["head"][:, k], "g") for k, a in enumerate("XYZ")}
    chans["11HEAD0000H3AVYA"] = (lab["rate_dps"], "deg/s")
    chans["11HEAD0000H3DSZV"] = (mask_mm, "mm")
    chans["11SEAT0000H3ACZA"] = (lab["seat"][:, 2], "g")
    chans["11SEAT0000H3ACZD"] = (lab["seat"][:, 2], "g")      # a CFC 60 copy: not chosen
    write_isomme(tmp_path / "rec", t, chans)
    s = import_record(tmp_path / "rec", tmp_path / "bag")
    assert s["map"].startswith("default") and s["gravity"] == "removed"
    assert json.loads(s["channels"])["/seat/imu linear_acceleration.z"] == "11SEAT0000H3ACZA"
    assert int(s["test_time_zero_ns"]) == pytest.approx(T_PRE * 1e9, abs=1)
    _assert_matches_truth(tmp_path / "bag")
    pos = bagio.read_bag(tmp_path / "bag").get("/head/position").values["point"]
    # down in J211 is −z here; pyisomme writes 7 significant digits
    assert pos[:, 2] == pytest.approx(-mask_mm * 1e-3, rel=1e-6, abs=1e-9)


# --- one-line errors ------------------------------------------------------------------------

def test_no_drive_channel_lists_what_it_found(tmp_path):
    t = np.arange(0.0, 0.1, 1e-3)
    write_isomme(tmp_path / "rec", t, {"11HEAD0000H3ACZA": (0 * t - 1, "g")})
    with pytest.raises(UserError, match=r"no drive channel.*11HEAD0000H3ACZA"):
        import_record(tmp_path / "rec", tmp_path / "bag")
    assert not (tmp_path / "bag").exists()


def test_incompatible_lengths_list_the_channels(tmp_path):
    t = np.arange(0.0, 0.2, 1e-3)
    head_x = np.where(t < 0.05, 0.1, np.nan)             # ends after 50 ms
    _write_csv(tmp_path / "r.csv", {"t": t, "seat_z": -1 + 0 * t, "head_x": head_x,
                                    "head_y": 0 * t})
    p = _cli("import", tmp_path / "r.csv", "--map", _csv_map(tmp_path / "m.yaml"), "-o",
             tmp_path / "bag")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    line = p.stderr.strip()
    assert "\n" not in line and "incompatible lengths" in line
    assert "seat_z: 200 samples" in line and "head_x: 50 samples" in line


def test_csv_needs_axes_and_units(tmp_path):
    t = np.arange(0.0, 0.1, 1e-3)
    _write_csv(tmp_path / "r.csv", {"t": t, "seat_z": -1 + 0 * t})
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({"channels": [
        {"source": "seat_z", "topic": "/seat/imu", "field": "linear_acceleration.z"}]}))
    with pytest.raises(UserError, match="axes: sae_j211"):
        import_record(tmp_path / "r.csv", tmp_path / "bag", tmp_path / "m.yaml")
    doc = yaml.safe_load((tmp_path / "m.yaml").read_text())
    doc["axes"] = "rep103"
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(UserError, match="seat_z: the record states no unit"):
        import_record(tmp_path / "r.csv", tmp_path / "bag", tmp_path / "m.yaml")


@pytest.mark.parametrize("module, reader", [("nptdms", "tdms"), ("pyisomme", "isomme")])
def test_missing_extra_names_it(monkeypatch, module, reader):
    import importlib
    monkeypatch.setitem(sys.modules, module, None)       # import raises ImportError
    mod = importlib.import_module(f"atb_neck_ros.importers.{reader}")
    with pytest.raises(UserError, match=r"pip install 'atb_neck_ros\[import\]'"):
        getattr(mod, f"_{module}")()


@pytest.mark.readme("atb-neck import")
def test_readme_worked_example(tmp_path):
    """The README's worked example, number for number: a J211 record with gravity removed at
    the instant of the seat pulse peak (held constant here), imported with --gravity removed."""
    t = np.arange(0.0, 0.05, 1e-3)
    row = {"seat_z": -10.0, "head_x": 2.43, "head_y": 2.76, "head_z": -15.66, "q": 20.0}
    _write_csv(tmp_path / "peak.csv", {"t": t, **{k: v + 0 * t for k, v in row.items()}})
    m = _csv_map(tmp_path / "map.yaml", [
        {"source": "head_z", "topic": "/head/imu", "field": "linear_acceleration.z", "unit": "g"},
        {"source": "q", "topic": "/head/imu", "field": "angular_velocity.y", "unit": "deg/s"}])
    p = _cli("import", tmp_path / "peak.csv", "--map", m, "--gravity", "removed", "-o",
             tmp_path / "bag", "--json")
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["gravity"] == "removed" and summary["gravity_reason"].startswith("forced")
    _, seat, head = _head_and_seat(tmp_path / "bag")
    assert seat.values["lin"][0, 2] == pytest.approx(107.87, abs=0.005)      # +11.00 G
    # the head pitches back (nose up) at 20 deg/s, so over the first sample its gravity
    # vector tilts: compare at t = 0, where it is still upright
    assert head.values["lin"][0] == pytest.approx([23.83, -27.07, 163.38], abs=0.005)
    assert head.values["ang"][0, 1] == pytest.approx(-0.3491, abs=5e-5)
