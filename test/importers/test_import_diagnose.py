"""End to end: a hidden-effect drop written as a lab would write it (ISO-MME, SAE J211 z down,
gravity removed, g and deg/s), imported with no map, then diagnosed: the hidden effect must
come back named with high confidence. Only the assertion reads the truth manifest."""

import json
from pathlib import Path

import numpy as np
import yaml

from atb_neck_ros import bagio
from atb_neck_ros.model import G

from .test_import import _cli, write_isomme

ROOT = Path(__file__).resolve().parents[2]
HIDDEN = ROOT / "test" / "data" / "hidden"


def test_isomme_hidden_muscle_imported_and_diagnosed(tmp_path):
    src = bagio.read_bag(HIDDEN / "hidden_muscle")
    chans = {}
    for loc, topic in (("SEAT", "/seat/imu"), ("HEAD", "/head/imu")):
        s = src.get(topic)
        lin = s.values["lin"].copy()
        lin[:, 2] -= G                       # gravity removed (the head stays upright here)
        for k, a in enumerate("XYZ"):
            chans[f"11{loc}0000H3AC{a}A"] = ((1 if a == "X" else -1) * lin[:, k] / G, "g")
    head = src.get("/head/imu")
    chans["11HEAD0000H3AVYA"] = (-np.degrees(head.values["ang"][:, 1]), "deg/s")
    write_isomme(tmp_path / "hm", head.t - src.t_zero, chans, "HM01")

    p = _cli("import", tmp_path / "hm", "-o", tmp_path / "bag")
    assert p.returncode == 0, p.stderr[-2000:]
    imported = bagio.read_bag(tmp_path / "bag")
    assert imported.custom["gravity"] == "removed"
    assert int(imported.custom["test_time_zero_ns"]) == int(src.custom["test_time_zero_ns"])
    # the bag the lab record was made from comes back (7 significant digits in ISO-MME files)
    for topic in ("/seat/imu", "/head/imu"):
        a, b = src.get(topic).values["lin"], imported.get(topic).values["lin"]
        assert np.max(np.abs(a - b)) < 2e-3        # m/s²; noise σ is 0.2 m/s²

    p = _cli("diagnose", tmp_path / "bag", "--config", ROOT / "config" / "l7_slip.yaml",
             "--drive", "/seat/imu", "--json")
    assert p.returncode == 0, p.stderr[-2000:]
    verdict = json.loads(p.stdout)["verdict"]
    truth = yaml.safe_load((HIDDEN / "manifest.yaml").read_text())["hidden_muscle"]["effect"]
    assert verdict["missing_effect"] == truth and verdict["confidence"] == "high", verdict
