"""The seven NBDL volunteers imported as docs/volunteers.md's "Import them as they are" types
it (the shipped map), once per test session for every worker (``test.atb.once``): each test
gets its own copy of a directory holding config/ (the repository's) and out/nbdl/<test>/."""

import shutil
from pathlib import Path

from test import atb as shared
from test import docs

ROOT = Path(__file__).resolve().parents[2]
CSVS = sorted((ROOT / "data" / "nbdl" / "15g").glob("*.csv"))


def _build(here: Path) -> list:
    shutil.copytree(ROOT / "config", here / "config")
    [imp] = docs.section_commands("Import them as they are")
    names = []
    for csv in CSVS:
        test = csv.stem.rsplit("_", 1)[1]
        args = imp.replace("data/nbdl/15g/nbdl_15g_1635.csv", str(csv)).replace(
            "out/nbdl/1635", f"out/nbdl/{test}").split()[1:]
        p = shared.cli(*args, cwd=here)               # in process: the command as typed
        assert p.returncode == 0, p.stderr[-2000:]
        names.append(test)
    return names


def imported(tmp_path_factory) -> Path:
    """A directory of this test's own: config/ and the seven in out/nbdl/<test>/."""
    names = shared.once(tmp_path_factory, "nbdl_seven", _build)
    here = shared.private_copy(tmp_path_factory, "nbdl_seven")
    assert sorted(p.name for p in (here / "out" / "nbdl").iterdir()) == names
    return here
