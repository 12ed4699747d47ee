"""Missing is not zero: a lab CSV without seat x imports with that axis marked, and the
diagnosis neither scores what the missing axis makes unpredictable nor names a pitch effect
(or "outside the library") because of it; with seat x the verdict is the true effect.

The record is made here from a truth model (l7_slip + head_pitch, a 7 G drop with a 1.5 G
fore-aft seat bump) with sensor noise on every channel, so the missing axis carries signal."""

import json
from pathlib import Path

import numpy as np
import pytest

from atb_neck_ros import bagio
from atb_neck_ros.analysis.evaluation.unmeasured import MARK
from atb_neck_ros.model import G, ModelSpec, build, simulate
from atb_neck_ros.synth import l7
from atb_neck_ros.synth.pulses import bump, drop_pulse
from test.atb import cli as _cli

ROOT = Path(__file__).resolve().parents[2]
HEAD_PITCH = {"S1": 150.0, "S2": 1854.54, "S3": 0.0, "S4": 0.7, "S5": 0.436332, "V1": 1.5,
              "V2": 0.0, "V3": 0.1}
COLUMNS = {"seat_x": ("/seat/imu", "linear_acceleration.x", "g"),
           "seat_y": ("/seat/imu", "linear_acceleration.y", "g"),
           "seat_z": ("/seat/imu", "linear_acceleration.z", "g"),
           "head_x": ("/head/imu", "linear_acceleration.x", "g"),
           "head_y": ("/head/imu", "linear_acceleration.y", "g"),
           "head_z": ("/head/imu", "linear_acceleration.z", "g"),
           "head_q": ("/head/imu", "angular_velocity.y", "rad/s")}


def write_lab_csv(path, seed=5):
    """A head-pitch drop as a lab exports it: REP-103 axes, G and rad/s, specific force,
    noise σ 0.02 G / 0.005 rad/s on every column."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, l7.T_END, l7.DT)
    fz = drop_pulse(t, l7.T_IMPACT, 7.0, 0.05, 0.11, l7.SEATED, jerk=0.4)
    f = np.c_[bump(t - l7.T_IMPACT, 0.05, 0.08, 1.5 * G), 0 * t, fz]
    eff = {k: dict(v) for k, v in l7.SLIP_III.items()}
    eff["head_pitch"] = dict(HEAD_PITCH)
    r = simulate(build(ModelSpec(eff)), t, f)
    truth = {"seat_x": f[:, 0] / G, "seat_y": f[:, 1] / G, "seat_z": f[:, 2] / G,
             "head_x": r.head_fx / G, "head_y": 0 * t, "head_z": r.head_fz / G,
             "head_q": r.head_rate}
    cols = {"t": t, **{k: v + rng.normal(0.0, 0.005 if k == "head_q" else 0.02, len(t))
                       for k, v in truth.items()}}
    rows = np.c_[tuple(cols.values())]
    path.write_text(",".join(cols) + "\n" + "\n".join(",".join(f"{v:.9g}" for v in row)
                                                      for row in rows) + "\n")


def write_map(path, columns):
    lines = ["axes: rep103", f"time_zero_s: {l7.T_IMPACT}", "channels:"]
    lines += [f"  - {{source: {c}, topic: {COLUMNS[c][0]}, field: {COLUMNS[c][1]}, "
              f"unit: {COLUMNS[c][2]}}}" for c in columns]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    d = tmp_path_factory.mktemp("lab")
    write_lab_csv(d / "lab.csv")
    out = {}
    for name, cols in (("with_x", list(COLUMNS)), ("without_x", [c for c in COLUMNS
                                                                  if c != "seat_x"])):
        write_map(d / f"{name}.yaml", cols)
        p = _cli("import", d / "lab.csv", "--map", d / f"{name}.yaml", "-o", d / name,
                 "--json")
        assert p.returncode == 0, p.stderr[-2000:]
        out[name] = (d / name, json.loads(p.stdout))
    return out


def test_import_marks_the_axes_it_wrote_as_zero(records):
    bag_path, summary = records["without_x"]
    assert "/seat/imu linear_acceleration.x" in summary["unmeasured"]
    mark = json.loads(bagio.read_bag(bag_path).custom[MARK])
    assert "/seat/imu linear_acceleration.x" in mark
    assert "/seat/imu linear_acceleration.z" not in mark
    assert any("/seat/imu linear_acceleration.x not in the record: written as 0" in d
               for d in summary["decisions"])
    _, full = records["with_x"]
    assert not any(u.startswith("/seat/imu linear") for u in full["unmeasured"])


def test_gravity_removed_summary_names_only_the_channels_it_has(tmp_path):
    t = np.arange(0.0, 0.6, 1e-3)
    z = drop_pulse(t, 0.3, 8.0, 0.05, 0.1, 0.15) / G - 1.0       # kinematic: gravity removed
    (tmp_path / "r.csv").write_text("t,sz,hz\n" + "\n".join(
        f"{a:.4f},{b:.6f},{1.2 * b:.6f}" for a, b in zip(t, z)) + "\n")
    (tmp_path / "m.yaml").write_text(
        "axes: rep103\nchannels:\n"
        "  - {source: sz, topic: /seat/imu, field: linear_acceleration.z, unit: g}\n"
        "  - {source: hz, topic: /head/imu, field: linear_acceleration.z, unit: g}\n")
    p = _cli("import", tmp_path / "r.csv", "--map", tmp_path / "m.yaml", "-o",
             tmp_path / "b", "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads(p.stdout)
    assert s["gravity"] == "removed"
    assert "(seat)" in s["gravity_action"] and "chest" not in s["gravity_action"]


def _quoted_verdict():
    """The verdict docs/cli.md quotes for this case (its "Missing is not zero" section)."""
    text = (ROOT / "docs" / "cli.md").read_text()
    return next(ln.strip() for ln in text.splitlines() if ln.strip().startswith("verdict: "))


@pytest.mark.readme("atb-neck import", "atb-neck diagnose")
def test_a_missing_seat_x_is_named_not_fitted(records):
    verdicts = {}
    for name, (bag_path, _) in records.items():
        p = _cli("diagnose", bag_path, "--config", ROOT / "config" / "l7_slip.yaml",
                 "--drive", "/seat/imu", "--json")
        assert p.returncode == 0, p.stderr[-2000:]
        verdicts[name] = json.loads(p.stdout)
    full, nox = verdicts["with_x"], verdicts["without_x"]
    # with seat x: the true effect, named with confidence, nothing said missing
    assert full["verdict"]["missing_effect"] == "head_pitch"
    assert full["verdict"]["confidence"] == "high"
    assert full["unmeasured"] == [] and "unmeasured" not in full["verdict"]
    # without it: the axis is named, the pitch joints are not judged, nothing is blamed on
    # "outside the library", and the channels the axis drives are not scored
    v = nox["verdict"]
    assert v["missing_effect"] not in {"neck_pitch", "head_pitch", "chin_chest", "flexion_hysteresis", "extensor_reflex"}
    assert "seat x" in v["reason"] and "outside the library" not in v["reason"]
    assert [u["axis"] for u in v["unmeasured"]] == ["/seat/imu linear_acceleration.x"]
    assert set(v["unmeasured"][0]["effects_not_judged"]) == {"neck_pitch", "head_pitch", "chin_chest", "flexion_hysteresis", "extensor_reflex"}
    assert not {c["effect"] for c in nox["candidates"]} & {"neck_pitch", "head_pitch", "chin_chest", "flexion_hysteresis", "extensor_reflex"}
    assert set(nox["baseline"]["rms"]) == {"head_fz"}
    assert set(full["baseline"]["rms"]) == {"head_fz", "head_fx", "head_rate"}
    # the text verdict as docs/cli.md quotes it
    p = _cli("diagnose", records["without_x"][0], "--config",
             ROOT / "config" / "l7_slip.yaml", "--drive", "/seat/imu")
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.startswith(_quoted_verdict()), (p.stdout[:400], _quoted_verdict())
