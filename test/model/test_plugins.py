"""Plugin effects (docs/design.md §8.1): loaded from a file, a module, the params file or an entry point,
first-class in the registry, config and candidates; a broken one is one line naming the file."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from atb_neck_ros import config
from atb_neck_ros.analysis.identification.diagnosis import candidates_for
from atb_neck_ros.errors import UserError
from atb_neck_ros.model import build
from atb_neck_ros.model.effects import REGISTRY, plugins

ROOT = Path(__file__).resolve().parents[2]
MOUNT = ROOT / "examples" / "effects" / "sensor_mount.py"

GOOD = '''
from atb_neck_ros.effects import SLIP, Effect, Param

def _force(p):
    k, gap = p["k_bite"], p["gap"]
    return SLIP, lambda s, s_rate, t, t_on: -k * (s - gap) if s > gap else 0.0

EFFECT = Effect(name="{name}", summary="a bite bar stops the slip beyond a gap",
                reference="test", absent="k_bite = 0",
                params=(Param("k_bite", "N/m", 2e4, 0.0, 1e5, "bite-bar stiffness"),
                        Param("gap", "m", 0.005, 0.0, 0.02, "slip before contact")),
                requires=("slip_joint",), force=_force)
'''


@pytest.fixture
def clean_registry():
    before = dict(REGISTRY)
    yield
    for name in set(REGISTRY) - set(before):
        REGISTRY.pop(name)
        plugins.SOURCES.pop(name, None)


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300, env=env)


def test_file_plugin_is_a_first_class_effect(tmp_path, clean_registry):
    f = tmp_path / "bite_bar.py"
    f.write_text(GOOD.format(name="bite_bar"))
    assert plugins.load(str(f)) == "bite_bar"
    assert plugins.load(str(f)) == "bite_bar"              # loading again: a no-op
    spec = config.load(ROOT / "config" / "l7_slip.yaml").spec
    assert "bite_bar" in candidates_for(spec)
    m = build(spec.with_effect("bite_bar", REGISTRY["bite_bar"].typical()))
    assert len(m.terms[0]) == 3                             # k1/c1, k2 and the bite bar


@pytest.mark.parametrize("body,words", [
    ("def broken(:\n", "SyntaxError"),
    ("import no_such_module_atb\n", "ModuleNotFoundError"),
    ("X = 1\n", "defines no EFFECT"),
    ("EFFECT = 3\n", "is not an atb_neck_ros.effects.Effect"),
    (GOOD.format(name="slip_joint"), "built-in effect"),
    (GOOD.format(name="bite2").replace('2e4, 0.0, 1e5', '2e4, 1e5, 0.0'), "bad bounds"),
    (GOOD.format(name="bite3").replace('0.005, 0.0, 0.02', '0.5, 0.0, 0.02'), "bad bounds"),
])
def test_broken_plugin_is_one_line_naming_the_file(tmp_path, body, words, clean_registry):
    f = tmp_path / "broken_plugin.py"
    f.write_text(body)
    with pytest.raises(UserError) as e:
        plugins.load(str(f))
    assert str(f) in str(e.value) and words in str(e.value) and "\n" not in str(e.value)


def test_broken_plugin_on_the_command_line(tmp_path):
    f = tmp_path / "broken_plugin.py"
    f.write_text("import no_such_module_atb\n")
    p = _cli("--plugin", f, "compare", "nobag", "--config", "nocfg")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.count("\n") == 1 and str(f) in p.stderr and "ModuleNotFound" in p.stderr


def test_two_plugins_may_not_share_a_name(tmp_path, clean_registry):
    (tmp_path / "a.py").write_text(GOOD.format(name="bite_bar"))
    (tmp_path / "b.py").write_text(GOOD.format(name="bite_bar"))
    plugins.load(str(tmp_path / "a.py"))
    with pytest.raises(UserError, match="already taken"):
        plugins.load(str(tmp_path / "b.py"))


def test_params_file_plugins_key_relative_and_dump_round_trip(tmp_path, clean_registry):
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "bite_bar.py").write_text(GOOD.format(name="bite_bar"))
    cfg_path = tmp_path / "cfg.yaml"
    cfg_path.write_text(textwrap.dedent("""\
        atb_neck:
          ros__parameters:
            plugins: [fx/bite_bar.py]
            effects:
              slip_joint: {enabled: true}
              bite_bar: {enabled: true, k_bite: 30000.0}
        """))
    cfg = config.load(cfg_path)
    assert cfg.spec.effects["bite_bar"] == {"k_bite": 30000.0, "gap": 0.005}
    out = tmp_path / "elsewhere" / "out.yaml"
    out.parent.mkdir()
    config.dump(cfg, out)
    body = yaml.safe_load(out.read_text())["atb_neck"]["ros__parameters"]
    assert body["plugins"] == ["../fx/bite_bar.py"]        # relative to the written file
    assert config.load(out).spec == cfg.spec
    bad = tmp_path / "bad.yaml"
    bad.write_text("atb_neck:\n  ros__parameters:\n    effects:\n      k9: {enabled: true}\n")
    with pytest.raises(UserError, match="unknown effect"):
        config.load(bad)


def test_plugin_before_or_after_the_subcommand(tmp_path):
    """A config naming a plugin effect needs the plugin: --plugin before the subcommand, after
    it, or in the file."""
    cfg = tmp_path / "mount.yaml"
    cfg.write_text(textwrap.dedent("""\
        atb_neck:
          ros__parameters:
            drive_topic: /seat/imu
            effects:
              slip_joint: {enabled: true}
              sensor_mount: {enabled: true, omega: 251.0, zeta: 0.15}
        """))
    bag = ROOT / "test" / "data" / "hidden_mount" / "hidden_mount_40"
    p = _cli("simulate", bag, "--config", cfg, "-o", tmp_path / "none")
    assert p.returncode == 2 and "sensor_mount" in p.stderr and "unknown effect" in p.stderr
    for k, args in enumerate((("--plugin", MOUNT, "simulate"), ("simulate", "--plugin", MOUNT))):
        p = _cli(*args, bag, "--config", cfg, "-o", tmp_path / f"out{k}")
        assert p.returncode == 0, p.stderr[-1000:]


def test_entry_point_plugin(tmp_path):
    """An installed distribution advertising the group atb_neck_ros.effects: its effect is
    known to every command without --plugin."""
    (tmp_path / "atb_bite_plugin.py").write_text(GOOD.format(name="bite_bar"))
    dist = tmp_path / "atb_bite_plugin-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: atb-bite-plugin\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[atb_neck_ros.effects]\nbite_bar = atb_bite_plugin\n")
    cfg = tmp_path / "bite.yaml"
    cfg.write_text("atb_neck:\n  ros__parameters:\n    drive_topic: /seat/imu\n    effects:\n"
                   "      slip_joint: {enabled: true}\n      bite_bar: {enabled: true}\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    p = _cli("simulate", ROOT / "test" / "data" / "hidden" / "hidden_none", "--config", cfg,
             "-o", tmp_path / "out", env=env)
    assert p.returncode == 0, p.stderr[-1000:]
    (dist / "entry_points.txt").write_text("[atb_neck_ros.effects]\nbad = no_such_mod_atb\n")
    p = _cli("compare", "x", "--config", cfg, env=env)
    assert p.returncode == 2 and "entry point bad" in p.stderr and "Traceback" not in p.stderr


def test_plugin_measurement_effect_is_fittable(clean_registry):
    """`fit` on a plugin's parameters: the example mount's ω, ζ from the hidden bag's head IMU."""
    from dataclasses import replace as dc_replace

    from atb_neck_ros.analysis.identification.fitting import fit, free_params, make_problem
    from atb_neck_ros.analysis.evaluation.runs import run
    plugins.load(str(MOUNT))
    bag = ROOT / "test" / "data" / "hidden_mount" / "hidden_mount_25"
    truth = yaml.safe_load((bag.parent / "manifest.yaml").read_text())[bag.name]["params"]
    cfg = dc_replace(config.load(ROOT / "config" / "l7_slip.yaml"), drive_topic="/seat/imu")
    spec = cfg.spec.with_effect("sensor_mount", REGISTRY["sensor_mount"].typical())
    free = [fp for fp in free_params(spec) if fp[0] == "sensor_mount"]
    f = fit(make_problem(run(cfg.with_spec(spec), bag)), spec, free, starts=1, probes=4)
    got = f.spec.effects["sensor_mount"]
    assert abs(got["omega"] - truth["omega"]) < 0.05 * truth["omega"]
    assert abs(got["zeta"] - truth["zeta"]) < 0.05
