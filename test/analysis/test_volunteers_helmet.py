"""docs/volunteers.md's "Corridors of the seven" and "The helmet question on real necks" as a
user types them, from the seven imported with the shipped map and their population (the
sections above them), run from a copy of the repository's config folder. Beside the quotes:
the drive named in the text is the median of the seven T1 x peaks (read from the CSVs, not
from the bags), and every curve's comparison in population_envelope.json says where the
model's limit lies and in which units, with the third party's digitisation named."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test import docs

from .seven import imported

ROOT = Path(__file__).resolve().parents[2]
ATB = [sys.executable, "-m", "atb_neck_ros.cli"]
CORRIDORS = "Corridors of the seven"
HELMET = "The helmet question on real necks"


def _run(cwd, cmd, timeout=900):
    p = subprocess.run(ATB + cmd.split()[1:], cwd=cwd, capture_output=True, text=True,
                       timeout=timeout)
    assert p.returncode == 0, p.stderr[-2000:]
    return p


@pytest.fixture(scope="module")
def seven(tmp_path_factory):
    """A directory with config/ and the seven imported into out/nbdl/ (docs' import line)."""
    return imported(tmp_path_factory)


@pytest.mark.readme("atb-neck report out/nbdl/1635 --config config/nbdl_typical.yaml -o out/nbdl_1635.html --corridors")
@pytest.mark.quotes(CORRIDORS)
def test_corridors_of_the_seven_as_written(seven):
    pytest.importorskip("arcgen")
    [cmd] = docs.section_commands(CORRIDORS)
    p = _run(seven, cmd)
    [quoted] = docs.quoted_blocks(CORRIDORS)
    docs.check_quoted(quoted, p.stderr)
    page = (seven / "out" / "nbdl_1635.html").read_text()
    section = page.split("<h2>In the record's frames</h2>", 1)[1].split("<h2>", 1)[0]
    assert "measured inside the corridor" in section and "ARCGen" in section
    assert section.count("<img ") == 1


@pytest.mark.readme("atb-neck envelope --population out/nbdl_population/population.json")
@pytest.mark.quotes(HELMET)
def test_the_helmet_question_as_written(seven):
    [pop] = docs.section_commands("The typical volunteer: a population of the seven")
    _run(seven, pop)
    [cmd] = docs.section_commands(HELMET)
    p = _run(seven, cmd)
    [quoted] = docs.quoted_blocks(HELMET)
    docs.check_quoted(quoted, p.stdout)
    # the drive: the median of the seven T1 x peaks, from the CSVs themselves
    peaks = {}
    for csv in sorted((ROOT / "data" / "nbdl" / "15g").glob("*.csv")):
        d = np.genfromtxt(csv, delimiter=",", names=True)
        peaks[csv.stem.rsplit("_", 1)[1]] = float(np.abs(d["t1_x_accel_g"]).max())
    median = sorted(peaks, key=peaks.get)[3]
    assert f"--drive-bag out/nbdl/{median}" in cmd
    assert f"{peaks[median]:.1f} G" in docs.section(HELMET)
    out = seven / "out" / "nbdl_envelope"
    doc = json.loads((out / "population_envelope.json").read_text())
    assert doc["cg_frame"]["name"] == "tragion" and doc["drives"][0]["rotating"] is True
    for who in ("population", "config_only"):
        for name in ("usaarl_longitudinal", "usaarl_vertical", "usaf_fixed_wing"):
            g = doc["guidance"][who][name]
            assert g["units"] == "kg (HSM)" and g["hsm"] == "the added mass"
            assert g["where"].startswith(("above", "below"))
            if name.startswith("usaarl"):
                assert "third party" in g["digitising"]
    assert (out / "helmet_guidance_tragion.png").stat().st_size > 20000
