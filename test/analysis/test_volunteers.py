"""docs/volunteers.md as a user types it: the seven NBDL volunteers imported with the shipped
map, compared in the record's own frames with the typical model, and the whole loop
(benchmarks/nbdl_volunteers.py). Beside the quotes, two checks against results we did not
make: the mean response of the other six rates each volunteer as an independent scoring of
these files did (medians 0.88, 0.85, 0.82, 0.92 on the four channels), and a neck that flexes
beats the thesis's locked one on every channel."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
from test import docs

from .seven import imported

ROOT = Path(__file__).resolve().parents[2]
ATB = [sys.executable, "-m", "atb_neck_ros.cli"]


def _medians(out, title):
    block = out.split(title, 1)[1]
    line = next(ln for ln in block.splitlines() if ln.strip().startswith("median"))
    return [float(v) for v in line.split()[1:]]


@pytest.mark.readme("atb-neck import data/nbdl", "atb-neck compare out/nbdl")
@pytest.mark.quotes("Compare with the typical volunteer")
def test_import_and_compare_as_written(tmp_path):
    [imp] = docs.section_commands("Import them as they are")
    [cmp_] = docs.section_commands("Compare with the typical volunteer")
    bag = str(tmp_path / "1635")
    p = subprocess.run(ATB + imp.replace("out/nbdl/1635", bag).split()[1:], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.count(": pass") == 3 and "FAIL" not in p.stdout
    p = subprocess.run(ATB + cmp_.replace("out/nbdl/1635", bag).split()[1:], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    [quoted] = docs.quoted_blocks("Compare with the typical volunteer")
    start = p.stdout.index("in the record's frames")
    docs.check_quoted(quoted, p.stdout[start:])
    # the report carries the same four ratings and their curves
    html_out = tmp_path / "1635.html"
    p = subprocess.run(ATB + ["report", bag, "--config", "config/nbdl_typical.yaml", "-o",
                              str(html_out)], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    page = html_out.read_text()
    section = page.split("<h2>In the record's frames</h2>", 1)[1].split("<h2>", 1)[0]
    for line in quoted[3:]:
        name, _, rating, band = line.split()
        assert f"<td>{name}</td>" in section and f"<td>{rating}</td><td>{band}</td>" in section
    assert section.count("<img ") == 1


@pytest.mark.readme("python benchmarks/nbdl_volunteers.py")
@pytest.mark.quotes("The seven, before and after")
def test_the_loop_on_seven_volunteers(tmp_path):
    [cmd] = docs.section_commands("The seven, before and after")
    png = tmp_path / "seven.png"
    args = cmd.replace("out/nbdl_volunteers.png", str(png)).split()[1:]
    p = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stderr[-2000:]
    [quoted] = docs.quoted_blocks("The seven, before and after")
    docs.check_quoted(quoted, p.stdout)
    assert png.stat().st_size > 10_000
    reference = _medians(p.stdout, "reference: the mean response of the other six")
    assert all(abs(a - b) <= 0.006 for a, b in zip(reference, (0.88, 0.85, 0.82, 0.92))), \
        reference
    thesis = _medians(p.stdout, "thesis model (iii)")
    typical = _medians(p.stdout, "typical model (config/nbdl_typical.yaml)")
    assert all(t > s for t, s in zip(typical, thesis)), (typical, thesis)
    assert re.search(r"whole walk-through [\d.]+ s", p.stdout)


@pytest.mark.readme("atb-neck population --subjects config/subjects/nbdl.yaml")
@pytest.mark.quotes("The typical volunteer: a population of the seven")
def test_population_of_the_seven_as_written(tmp_path_factory):
    """The seven imported where the subjects file expects them (test/analysis/seven.py), then
    the documented command, run from a copy of the repository's config folder."""
    tmp_path = imported(tmp_path_factory)
    [cmd] = docs.section_commands("The typical volunteer: a population of the seven")
    p = subprocess.run(ATB + cmd.split()[1:], cwd=tmp_path, capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stderr[-2000:]
    [quoted] = docs.quoted_blocks("The typical volunteer: a population of the seven")
    docs.check_quoted(quoted, p.stdout)
    typical = (tmp_path / "out" / "nbdl_population" / "typical.yaml").read_text()
    assert "drive_rotation: true" in typical and "head_mass: 4.5" in typical
