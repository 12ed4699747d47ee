"""config/foxglove/atb_neck.json: a Foxglove layout in the app's export format (configById +
a split tree of panel ids; "Layouts → Import from file…"). Every plotted path must resolve to a
field of a message the project writes (checked on real messages of a simulate output), every
panel in the tree must be configured, and the limit lines must be the tolerance set's."""

import json
import re
from pathlib import Path

import pytest

from atb_neck_ros.injury.tolerances import tolerance_set
from atb_neck_ros.messages import PREDICTED_TOPICS

from test.bagio.test_foxglove_readable import _rosbags, flatten
from test.atb import cli

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = json.loads((ROOT / "config" / "foxglove" / "atb_neck.json").read_text())


def _leaves(node):
    if isinstance(node, str):
        return [node]
    assert set(node) >= {"first", "second", "direction"} and node["direction"] in ("row",
                                                                                  "column")
    return _leaves(node["first"]) + _leaves(node["second"])


def _script_outputs():
    out = {}
    for script in LAYOUT["userNodes"].values():
        src = script["sourceCode"]
        topic = re.search(r'export const output = "([^"]+)"', src).group(1)
        assert topic.startswith("/foxglove_script/")
        out[topic] = dict((k, float(v)) for k, v in re.findall(r"(\w+): (-?[\d.]+),", src))
    return out


def test_every_panel_in_the_tree_is_configured_and_used():
    leaves = _leaves(LAYOUT["layout"])
    assert sorted(leaves) == sorted(LAYOUT["configById"])
    assert len(set(leaves)) == len(leaves)


@pytest.fixture(scope="module")
def fields(tmp_path_factory):
    """topic -> field paths of real messages: a simulate output of the L7 bag (the
    reconstruction, not the original recording) carries the inputs and predicted topics."""
    out = tmp_path_factory.mktemp("layout") / "sim"
    p = cli("simulate", ROOT / "bags" / "l7_drop_10g", "--config",
            ROOT / "config" / "l7_slip.yaml", "-o", out)
    assert p.returncode == 0, p.stderr
    msgs = _rosbags(next(out.glob("*.mcap")))
    return {topic: set(flatten(items[0][2])) for topic, items in msgs.items()}


def test_every_plotted_path_is_a_field_we_publish(fields):
    scripts = _script_outputs()
    plotted = set()
    for pid, cfg in LAYOUT["configById"].items():
        if not pid.startswith("Plot!"):
            continue
        for path in cfg["paths"]:
            topic, _, field = path["value"].partition(".")
            plotted.add(topic)
            if topic in scripts:
                assert field in scripts[topic], path["value"]
            else:
                assert field in fields[topic], path["value"]
    assert set(PREDICTED_TOPICS) <= plotted and "/head/imu" in plotted


def test_layout_shows_what_the_issue_asks():
    values = {p["value"] for c in LAYOUT["configById"].values() for p in c.get("paths", [])}
    for v in ("/head/imu.linear_acceleration.z", "/predicted/head/imu.linear_acceleration.z",
              "/head/imu.linear_acceleration.x", "/predicted/head/imu.linear_acceleration.x",
              "/head/imu.angular_velocity.y", "/predicted/head/imu.angular_velocity.y",
              "/predicted/neck/joint_states.position[0]",          # c7_t1_slip: compression
              "/predicted/neck/load.wrench.force.z", "/predicted/neck/load.wrench.torque.y",
              # margins (messages.py): force.z axial, torque.y moment, torque.x 1 − Nij,
              # torque.z DRI
              "/predicted/injury/margin.wrench.force.z", "/predicted/injury/margin.wrench.torque.y",
              "/predicted/injury/margin.wrench.torque.x", "/predicted/injury/margin.wrench.torque.z"):
        assert v in values, v
    diag = [c for k, c in LAYOUT["configById"].items() if k.startswith("Diagnostic")]
    assert diag and all(c["topicToRender"] == "/diagnostics" for c in diag)


def test_limit_lines_are_the_tolerance_set():
    ts = tolerance_set("fmvss208_h3_50m")
    lim = _script_outputs()["/foxglove_script/neck_limits"]
    # signs of /predicted/neck/load: force.z > 0 tension, torque.y > 0 flexion
    assert lim == {"tension_N": ts.tension_limit, "compression_N": -ts.compression_limit,
                   "flexion_Nm": ts.flexion_limit, "extension_Nm": -ts.extension_limit}


def test_3d_panel_shows_the_moving_figure_from_the_side(fields):
    """The 3D panel follows frame seat and draws predicted/body, which a simulate output
    carries as a MarkerArray in frame seat; its camera looks along the y axis (x forward to
    the right, z up): a side view of the sagittal plane the model moves in."""
    import math
    from atb_neck_ros.messages import BODY_TOPIC
    (panel,) = [c for k, c in LAYOUT["configById"].items() if k.startswith("3D!")]
    assert panel["followTf"] == "seat" and panel["followMode"] == "follow-pose"
    assert panel["topics"][BODY_TOPIC]["visible"]
    assert BODY_TOPIC in fields and fields[BODY_TOPIC] >= {"markers[0].header.frame_id",
                                                          "markers[0].pose.position.x"}
    # the app's camera (three.js spherical (r, φ, θ = −thetaOffset), rotated +90° about x):
    # position = r·(sin φ sin θ, −sin φ cos θ, cos φ), looking at the target
    cam = panel["cameraState"]
    phi, theta = math.radians(cam["phi"]), -math.radians(cam["thetaOffset"])
    pos = (math.sin(phi) * math.sin(theta), -math.sin(phi) * math.cos(theta), math.cos(phi))
    assert pos == pytest.approx((0.0, -1.0, 0.0), abs=1e-9)    # from the right: +x to the right
    assert cam["perspective"] is False                          # orthographic: a true side view
    # next to the plots: in the same layout tree as every Plot panel
    assert "3D!body" in _leaves(LAYOUT["layout"])
