import textwrap

import pytest

from atb_neck_ros import config
from atb_neck_ros.errors import UserError
from test.atb import cli

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def _write(tmp_path, body):
    p = tmp_path / "c.yaml"
    p.write_text("atb_neck:\n  ros__parameters:\n" + textwrap.indent(textwrap.dedent(body), "    "))
    return p


@pytest.mark.parametrize("name", ["l7_slip", "l7_ball_socket_gebod", "l7_ball_socket_stiff"])
def test_shipped_configs_load(name):
    cfg = config.load(ROOT / "config" / f"{name}.yaml")
    assert cfg.drive_topic == "/chest/imu"


def test_thesis_values_in_si():
    s = config.load(ROOT / "config/l7_slip.yaml").spec.effects
    assert s["slip_joint"]["k1"] == pytest.approx(50 * 4.4482216152605 / 0.0254, rel=1e-5)
    assert s["slip_hardening"]["k2"] == pytest.approx(100 * 4.4482216152605 / 0.0254 ** 2, rel=1e-5)
    assert s["slip_joint"]["c1"] == pytest.approx(1.5 * 4.4482216152605 / 0.0254, rel=1e-5)
    g = config.load(ROOT / "config/l7_ball_socket_stiff.yaml").spec.effects["head_pitch"]
    # docs/design.md §4.3 gives 971.043 N·m/rad; 150 in·lb/deg converts to 971.033 (1e-5 apart)
    assert g["S1"] == pytest.approx(150 * 4.4482216152605 * 0.0254 * 180 / 3.141592653589793,
                                    rel=1e-4)


@pytest.mark.parametrize("body,key", [
    ("bogus: 1\n", "bogus"),
    ("effects:\n  slip_hardening: {enabled: true, k2: 1000.0}\n", "effects.slip_hardening"),
    ("effects:\n  slip_joint: {enabled: true, k1: -5.0, c1: 1.0}\n", "effects.slip_joint.k1"),
    ("segments: {head_mass: -1.0}\n", "segments.head_mass"),
    ("effects:\n  slip_joint: {enabled: true, kk: 1.0}\n", "effects.slip_joint.kk"),
    ("effects:\n  wobble: {enabled: true}\n", "effects.wobble"),
])
def test_bad_config_names_the_key(tmp_path, body, key):
    with pytest.raises(UserError) as e:
        config.load(_write(tmp_path, body))
    assert key in str(e.value) and "\n" not in str(e.value)


def test_bad_config_cli_one_line_nonzero(tmp_path):
    cfg = _write(tmp_path, "effects:\n  slip_joint: {enabled: true, k1: -5.0, c1: 1.0}\n")
    p = cli("simulate", "x", "--config", cfg, "-o", tmp_path / "o", cwd=".")
    assert p.returncode != 0
    assert p.stderr.strip().count("\n") == 0 and "effects.slip_joint.k1" in p.stderr
    assert "Traceback" not in p.stderr


def test_round_trip(tmp_path):
    cfg = config.load(ROOT / "config/l7_slip.yaml")
    config.dump(cfg, tmp_path / "o.yaml", header="round trip")
    again = config.load(tmp_path / "o.yaml")
    assert again.spec.effects == cfg.spec.effects and again.drive_topic == cfg.drive_topic


def test_markers_rate_is_a_node_setting_with_a_range():
    """markers.rate (Hz, predicted/body figures a second; 0 = none): default 50, kept through
    to_params (the node declares it), refused outside [0, 1000] Hz in one line."""
    from atb_neck_ros import config as cfgmod
    from atb_neck_ros.errors import UserError
    assert cfgmod.from_params({}).markers_rate == 50.0
    cfg = cfgmod.from_params({"markers.rate": 0.0})
    assert cfg.markers_rate == 0.0 and cfgmod.to_params(cfg)["markers.rate"] == 0.0
    for bad in (-1.0, 5000.0):
        with pytest.raises(UserError, match=r"markers.rate: .* Hz is outside \[0, 1000\] Hz"):
            cfgmod.from_params({"markers.rate": bad})
