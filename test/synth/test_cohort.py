"""The synthetic cohort (atb-neck make-bags --cohort): nine subjects whose 10 G drop peaks lie
inside the thesis's nine-subject envelopes (§5.1), labelled SYNTHETIC everywhere the L7 bag
says reconstruction, with a subjects file the other commands read and a test-only truth."""


import numpy as np
import pytest
import yaml

from atb_neck_ros import bagio
from atb_neck_ros.model import G
from atb_neck_ros.model import subjects as S
from atb_neck_ros.synth import cohort
from test.atb import cli

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("cohort")
    p = cli("make-bags", "--cohort", out)
    assert p.returncode == 0, p.stderr
    assert "SYNTHETIC" in p.stdout and "subject C09 (9/9)" in p.stderr
    return out


def test_nine_subjects_spread_over_the_aircrew_band_with_their_own_necks(made):
    sf = S.load(made / "subjects.yaml")
    assert len(sf.subjects) == 9 and len(sf.records) == 9 * len(cohort.HELMETS)
    h = sorted(s.anthropometry["height_m"] for s in sf.subjects.values())
    m = sorted(s.anthropometry["mass_kg"] for s in sf.subjects.values())
    lo_h, hi_h = (cohort.STATURE_M[0] + z * cohort.STATURE_M[1] for z in (-1.6449, 1.6449))
    lo_m, hi_m = (cohort.MASS_KG[0] + z * cohort.MASS_KG[1] for z in (-1.6449, 1.6449))
    assert lo_h <= h[0] and h[-1] <= hi_h and h[-1] - h[0] > 0.6 * (hi_h - lo_h)
    assert lo_m <= m[0] and m[-1] <= hi_m and m[-1] - m[0] > 0.6 * (hi_m - lo_m)
    truth = yaml.safe_load((made / "truth.yaml").read_text())
    k1 = [v["parameters"]["effects.slip_joint.k1"] for v in truth["subjects"].values()]
    assert len(set(k1)) == 9 and np.std(np.log(k1)) > 0.05
    for key in ("effects.slip_joint.k1", "effects.slip_hardening.k2", "effects.slip_joint.c1"):
        assert truth["population"][key]["distribution"] == "lognormal"
    # the helmets are the study's known configurations, folded into the head segment
    helmets = {(r.helmet["dm"], r.helmet["dx"]) for r in sf.records}
    assert helmets == {(dm, dx) for _, dm, dx, _ in cohort.HELMETS}


def test_peaks_at_the_10g_drop_inside_the_published_envelopes(made):
    """Read from the bags as written (noise included), gravity removed (the published Z
    numbers are kinematic; the bags' IMUs read specific force, +1 G at rest)."""
    sf = S.load(made / "subjects.yaml")
    heads = []
    for rec in sf.records:
        bag = bagio.read_bag(rec.bag)
        chest = bag.get("/chest/imu").values["lin"][:, 2].max() / G - 1.0
        head = bag.get("/head/imu").values["lin"][:, 2].max() / G - 1.0
        assert cohort.CHEST_ENVELOPE_G[0] <= chest <= cohort.CHEST_ENVELOPE_G[1], rec.name
        assert cohort.HEAD_ENVELOPE_G[0] <= head <= cohort.HEAD_ENVELOPE_G[1], rec.name
        heads.append(head)
    assert max(heads) - min(heads) > 0.5          # subjects differ


def test_synthetic_labels_everywhere(made):
    manifest = (made / "subjects.yaml").read_text()
    assert manifest.startswith("# SYNTHETIC")
    assert S.load(made / "subjects.yaml").provenance == cohort.SYNTHETIC_NOTE
    assert (made / "truth.yaml").read_text().startswith("# TEST-ONLY")
    for rec in S.load(made / "subjects.yaml").records:
        custom = bagio.read_bag(rec.bag, topics=["/seat/imu"]).custom
        assert custom["provenance"] == cohort.SYNTHETIC_NOTE, rec.name
        assert custom["provenance"].startswith("SYNTHETIC") and "test_time_zero_ns" in custom
    # what a user sees: compare's note line names it, as it names the L7 reconstruction
    rec = S.load(made / "subjects.yaml").records[0]
    p = cli("compare", rec.bag, "--config", "config/l7_slip.yaml", "--drive", "/seat/imu")
    assert p.returncode == 0, p.stderr
    assert "note: this bag is SYNTHETIC" in p.stdout


def test_noise_on_every_sensor_and_the_seed_decides(made, tmp_path):
    sf = S.load(made / "subjects.yaml")
    bag = bagio.read_bag(sf.records[0].bag)
    for topic in ("/seat/imu", "/chest/imu", "/head/imu", "/head/position", "/chest/position"):
        s = bag.get(topic)
        v = s.values["lin"] if "lin" in s.values else next(iter(s.values.values()))
        quiet = v[(s.t > 0.2) & (s.t < 0.28)]            # free fall: only noise moves
        assert np.std(np.diff(quiet[:, 0])) > 0, topic
    cohort.make_cohort(tmp_path, seed=21)
    assert (tmp_path / "subjects.yaml").read_text() == (made / "subjects.yaml").read_text()
