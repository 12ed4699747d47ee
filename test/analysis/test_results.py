"""The diagnosis as a results object and the one JSON encoder: the document holds plain
values only (its fitted objects are attributes), survives JSON and pickling (a pool worker's
answer), and prints as ``atb-neck diagnose`` does. The L7 bag is a RECONSTRUCTION from
published peak values, not the original recording."""

import json
import math
import pickle

import numpy as np

from atb_neck_ros import config
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.analysis.identification.diagnosis import diagnose
from atb_neck_ros.analysis.identification.fitting import Fit
from atb_neck_ros.jsondoc import dumps, plain
from atb_neck_ros.model import ModelSpec
from atb_neck_ros.testing import L7_BAG

from ..atb import ROOT, cli


def _keys(o):
    if isinstance(o, dict):
        for k, v in o.items():
            yield k
            yield from _keys(v)
    elif isinstance(o, (list, tuple)):
        for v in o:
            yield from _keys(v)


def test_the_one_encoder_gives_what_json_holds():
    doc = {"a": np.float64(1.5), "b": np.int64(3), "c": np.bool_(True), "d": float("nan"),
           "e": (np.float32(2.0), -math.inf), 1: "one"}
    assert plain(doc) == {"a": 1.5, "b": 3, "c": True, "d": None, "e": [2.0, None], "1": "one"}
    assert json.loads(dumps(doc)) == plain(doc)
    assert "NaN" not in dumps({"x": float("nan")})      # JSON has no NaN: null


def test_a_diagnosis_is_a_document_with_its_fits_beside_it(capsys):
    r = run(config.load(ROOT / "config" / "l7_slip.yaml"), L7_BAG)
    d = diagnose(r, workers=1, progress=lambda m: None)
    assert not [k for k in _keys(dict(d)) if str(k).startswith("_")]
    assert isinstance(d.fits["baseline"], Fit) and isinstance(d.chain_spec, ModelSpec)
    assert {c["effect"] for c in d["candidates"]} <= set(d.fits)
    assert d.problem.n > 0
    assert json.loads(json.dumps(d.to_json())) == d.to_json()
    back = pickle.loads(pickle.dumps(d))
    assert dict(back) == dict(d) and set(back.fits) == set(d.fits)
    assert back.fits["baseline"].rss == d.fits["baseline"].rss
    assert back.chain_spec == d.chain_spec
    lines = d.summary().splitlines()
    assert lines[0].startswith("verdict: ") and len(lines) == len(d["candidates"]) + 2
    # the command prints the same summary
    p = cli("diagnose", L7_BAG, "--config", ROOT / "config" / "l7_slip.yaml")
    assert p.returncode == 0 and p.stdout.startswith(lines[0] + "\n")
