"""Records of people: the seven NBDL 15 G frontal volunteer tests (data/nbdl/15g) imported with
the shipped map (config/import/nbdl.yaml). Every check passes; wrong declarations (the
accelerations declared body-fixed, the angle in radians, the angular acceleration in deg/s²)
fail one; the topics agree with what is computed here from the CSV columns directly."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from atb_neck_ros import bagio
from atb_neck_ros.errors import UserError
from atb_neck_ros.importers import import_record
from atb_neck_ros.model import G
from atb_neck_ros.model.chain import to_body as model_to_body
from atb_neck_ros.importers.kinematics import to_body
from test.atb import cli

ROOT = Path(__file__).resolve().parents[2]
MAP = ROOT / "config" / "import" / "nbdl.yaml"
RECORDS = sorted((ROOT / "data" / "nbdl" / "15g").glob("nbdl_15g_*.csv"))
TESTS = [p.stem.rsplit("_", 1)[1] for p in RECORDS]


def _csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def _map(tmp_path, change):
    m = yaml.safe_load(MAP.read_text())
    change(m)
    p = tmp_path / "map.yaml"
    p.write_text(yaml.safe_dump(m, allow_unicode=True))
    return p


def _channels(m, kind):
    return [c for c in m["channels"] if c["kind"] == kind]


def test_seven_records_ship_with_their_provenance():
    assert TESTS == ["1635", "1636", "1637", "1638", "1639", "1641", "1644"]
    notice = (ROOT / "data" / "nbdl" / "NOTICE").read_text()
    for needle in ("NHTSA Biomechanics Test Database", "Ewing", "Hartlen", "ARCGen",
                   "measurement values only"):
        assert needle in notice


@pytest.mark.parametrize("path", RECORDS, ids=TESTS)
def test_shipped_map_imports_and_every_check_passes(tmp_path, path):
    s = import_record(path, tmp_path / "bag", MAP)          # no other option
    names = [c["name"] for c in s["checks"]]
    assert len(names) == 3 and "angle" in names[0] and " x " in names[1] and " z " in names[2]
    assert all(c["passed"] for c in s["checks"]), s["checks"]
    bag = bagio.read_bag(tmp_path / "bag")
    stored = json.loads(bag.meta("checks"))
    assert [set(c) >= {"name", "value", "limit", "passed"} for c in stored] == [True] * 3
    assert [c["passed"] for c in stored] == [True] * 3
    assert bag.meta("drive_topic") == "/chest/imu" and bag.meta("gravity") == "removed"
    assert "head CG" in " ".join(s["decisions"]) and "CFC 180" in " ".join(s["decisions"])


@pytest.mark.parametrize("change, failing", [
    (lambda m: m.update(frame="body"), "displacement"),
    (lambda m: [c.update(unit="rad") for c in _channels(m, "angle")], "angle"),
    (lambda m: [c.update(unit="deg/s²") for c in _channels(m, "angular_acceleration")],
     "angle"),
], ids=["accelerations declared body-fixed", "angle declared rad",
        "angular acceleration declared deg/s2"])
def test_a_wrong_declaration_fails_a_check_on_every_record(tmp_path, change, failing):
    m = _map(tmp_path, change)
    for k, path in enumerate(RECORDS):
        s = import_record(path, tmp_path / f"bag{k}", m)
        failed = [c["name"] for c in s["checks"] if not c["passed"]]
        assert failed and all(failing in n for n in failed), (path.name, s["checks"])


def test_wrong_declaration_exits_nonzero_and_prints_fail(tmp_path):
    m = _map(tmp_path, lambda m: m.update(frame="body"))
    p = cli("import", RECORDS[0], "--map", m, "-o", tmp_path / "bag")
    assert p.returncode == 1 and ": FAIL" in p.stdout, p.stdout + p.stderr
    assert (tmp_path / "bag").exists()          # written: the checks say what is wrong


def test_topics_agree_with_the_csv_computed_here(tmp_path):
    d = _csv(RECORDS[0])
    import_record(RECORDS[0], tmp_path / "bag", MAP)
    bag = bagio.read_bag(tmp_path / "bag")
    dt = 5e-4
    for topic, seg in (("/chest/imu", "t1"), ("/head/imu", "head")):
        imu = bag.get(topic).values
        beta = np.radians(d[f"{seg}_y_rot_deg"])
        # at rest (the CSV's first row is all 0): upright, specific force 1 G up
        assert imu["lin"][0] == pytest.approx([0.0, 0.0, G], abs=1e-12)
        # back to sled axes by the measured angle, gravity taken out: the CSV's accelerations
        c, s = np.cos(beta), np.sin(beta)
        fx, fz = imu["lin"][:, 0], imu["lin"][:, 2]
        ax, az = fx * c + fz * s, -fx * s + fz * c - G
        assert ax == pytest.approx(d[f"{seg}_x_accel_g"] * G, abs=1e-9)
        assert az == pytest.approx(d[f"{seg}_z_accel_g"] * G, abs=1e-9)
        assert np.all(imu["lin"][:, 1] == 0.0)
        # orientation: the measured pitch about y
        q = imu["quat"]
        assert np.all(q[:, [0, 2]] == 0.0)
        assert 2 * np.arctan2(q[:, 1], q[:, 3]) == pytest.approx(beta, abs=1e-12)
    # drive pitch rate: central difference of the T1 angle
    beta = np.radians(d["t1_y_rot_deg"])
    rate = bag.get("/chest/imu").values["ang"]
    assert rate[1:-1, 1] == pytest.approx((beta[2:] - beta[:-2]) / (2 * dt), abs=1e-9)
    assert np.all(rate[:, [0, 2]] == 0.0)
    # head pitch rate: from rest, its integral reproduces the angle within the check's limit
    w = bag.get("/head/imu").values["ang"][:, 1]
    alpha = d["head_y_rot_accel_rad_s2"]
    assert np.diff(w) == pytest.approx(0.5 * (alpha[1:] + alpha[:-1]) * dt, abs=1e-9)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * dt)])
    limit = json.loads(bag.meta("checks"))[0]["limit"]
    assert np.degrees(np.abs(theta - np.radians(d["head_y_rot_deg"]))).max() < limit


def test_rotation_is_the_models():
    for phi in (-0.7, 0.0, 0.3, 1.4):
        assert to_body(np.array([phi]), np.array([1.3]), np.array([-0.4])) == \
            pytest.approx(model_to_body(phi, 1.3, -0.4), abs=1e-15)
    # positive pitch tips +z toward +x (flexion): pitched 90°, body +z lies along seat +x
    x, z = to_body(np.pi / 2, 1.0, 0.0)
    assert (x, z) == pytest.approx((0.0, 1.0), abs=1e-15)


def test_body_frame_declared_accelerations_are_not_rotated(tmp_path):
    d = _csv(RECORDS[0])
    s = import_record(RECORDS[0], tmp_path / "bag", _map(tmp_path, lambda m: m.update(
        frame="body")))
    lin = bagio.read_bag(tmp_path / "bag").get("/chest/imu").values["lin"]
    beta = np.radians(d["t1_y_rot_deg"])       # gravity removed: added in the body frame
    assert lin[:, 0] == pytest.approx(d["t1_x_accel_g"] * G - G * np.sin(beta), abs=1e-9)
    assert lin[:, 2] == pytest.approx(d["t1_z_accel_g"] * G + G * np.cos(beta), abs=1e-9)
    assert not all(c["passed"] for c in s["checks"])


def test_per_channel_gravity_included(tmp_path):
    """gravity is map-level with a per-channel override: a T1 z declared gravity included is
    taken as specific force (no 1 G added)."""
    def change(m):
        for c in m["channels"]:
            if c["source"] == "t1_z_accel_g":
                c["gravity"] = "included"
    import_record(RECORDS[0], tmp_path / "bag", _map(tmp_path, change))
    lin = bagio.read_bag(tmp_path / "bag").get("/chest/imu").values["lin"]
    assert lin[0] == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("change, says", [
    (lambda m: m.pop("frame"), r"channels\[0\] \(t1_x_accel_g\): frame not declared"),
    (lambda m: m.update(frame="sensor"), r"frame 'sensor'"),
    (lambda m: m.pop("gravity"), r"gravity not declared"),
    (lambda m: m["channels"][2].update(unit="mm"), r"channels\[2\] \(t1_y_rot_deg\) unit: 'mm'"),
    (lambda m: m["channels"][0].update(unit="furlong"), r"channels\[0\].*unit.*furlong"),
    (lambda m: m["channels"][7].update(unit="rad/s"), r"not a unit of angular_acceleration"),
    (lambda m: m["channels"][3].update(unit="g"), r"channels\[3\].*displacement"),
    (lambda m: m["channels"][0].update(kind="velocity"), r"kind 'velocity'"),
    (lambda m: m["channels"][2].update(axis="x"), r"axis 'x' for angle"),
    (lambda m: m["channels"][9].update(relative_to="/seat/imu"), r"relative_to /seat/imu"),
    (lambda m: m.update(drive_topic="/head/imu"), r"drive_topic '/head/imu'"),
    (lambda m: m["channels"][0].update(colour="red"), r"unknown key\(s\) colour"),
])
def test_bad_declarations_are_one_line_errors_naming_the_key(tmp_path, change, says):
    with pytest.raises(UserError, match=says) as e:
        import_record(RECORDS[0], tmp_path / "bag", _map(tmp_path, change))
    assert "\n" not in str(e.value)


SECTION = "Records of people: frames, angles and checks"


@pytest.mark.readme("atb-neck import")
@pytest.mark.quotes(SECTION)
def test_docs_section_runs_as_quoted(tmp_path):
    from test import docs
    (tmp_path / "bags").mkdir()                  # outputs stay out of the tree
    cmds = docs.section_commands(SECTION)
    assert cmds == ["atb-neck import data/nbdl/15g/nbdl_15g_1635.csv --map "
                    "config/import/nbdl.yaml -o bags/nbdl_1635"]
    out = docs.run_atb_neck(cmds, tmp_path, links=("config", "data"))
    docs.check_quoted(docs.quoted_blocks(SECTION)[0], out[0])


def test_gravity_from_the_command_line_only_where_the_map_is_silent(tmp_path):
    bare = _map(tmp_path, lambda m: m.pop("gravity"))
    s = import_record(RECORDS[0], tmp_path / "bag", bare, gravity="removed")
    assert all(c["passed"] for c in s["checks"]) and s["gravity"] == "removed"
    with pytest.raises(UserError, match=r"gravity removed declared in the map, --gravity "
                                        r"included given"):
        import_record(RECORDS[0], tmp_path / "bag2", MAP, gravity="included")


def test_sae_j211_axes_give_the_same_topics(tmp_path):
    """The same record written in SAE J211 axes (y right, z down: z and rotations about y
    negated) and declared so imports to the same topics."""
    d = _csv(RECORDS[0])
    flip = [n for n in d.dtype.names if "_z_" in n or "_y_rot" in n]
    cols = {n: (-d[n] if n in flip else d[n]) for n in d.dtype.names}
    path = tmp_path / "j211.csv"
    np.savetxt(path, np.c_[tuple(cols.values())], delimiter=",", header=",".join(cols),
               comments="", fmt="%.10g")
    j211 = _map(tmp_path, lambda m: m.update(axes="sae_j211"))
    a = import_record(path, tmp_path / "j211", j211)
    b = import_record(RECORDS[0], tmp_path / "rep103", MAP)
    assert [c["value"] for c in a["checks"]] == pytest.approx([c["value"] for c in b["checks"]])
    for topic in ("/chest/imu", "/head/imu"):
        x, y = (bagio.read_bag(tmp_path / n).get(topic).values for n in ("j211", "rep103"))
        for key in ("lin", "ang", "quat"):
            assert x[key] == pytest.approx(y[key], abs=1e-9)


def test_an_acceleration_offset_is_within_the_limit_it_predicts():
    """An offset b (here 0.05 G, nothing else) integrates to b·T²/2; the check's offset budget
    is that, so a record whose only fault is a steady offset passes; one whose target is off
    by three times as much (1.5·b·T² against a budget of 0.61·b·T²) fails."""
    from atb_neck_ros.importers.checks import integration_check
    t = np.arange(600) * 5e-4
    b = 0.05 * G
    c = integration_check("offset", np.full_like(t, b), 0 * t, t, 100, 1e3, "mm")
    assert c["value"] == pytest.approx(b * t[-1] ** 2 / 2 * 1e3, abs=1e-4) and c["passed"]
    off = integration_check("offset", np.full_like(t, b), -b * t ** 2, t, 100, 1e3, "mm")
    assert not off["passed"]
