"""The README and docs/ as a user reads them: the main command end to end with its quoted
output line for line, the pytest example as written, every command a doc tells a user to type
exercised by some test, every quoted output checked by some test, and nothing pointing outside
the repository. How tests declare what they run and check: ``test/docs.py``.
"""

import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from test import docs

ROOT = docs.ROOT
README = docs.README
IN_SUITE_VENV = Path(sys.prefix).resolve() == (ROOT / ".venv").resolve()
needs_suite_venv = pytest.mark.skipif(not IN_SUITE_VENV,
                                      reason="runs the README's commands in the suite's .venv")


def test_block_parser_on_a_sample():
    text = ("# A\n\n    ./scripts/l7   # main\n    atb-neck replay BAG -o D\n\ntext\n\n"
            "```python\nimport pytest\n```\n\n```\npytest test_x.py\n```\n")
    assert docs.commands(text) == ["./scripts/l7", "atb-neck replay BAG -o D",
                                   "pytest test_x.py"]
    assert docs.covers("atb-neck replay", "atb-neck replay BAG -o D")
    assert not docs.covers("atb-neck", "atb-neck replay BAG")
    assert not docs.covers("atb-neck play", "atb-neck replay BAG")


def test_quote_checker_on_a_sample():
    quoted = ["run  out/x_<time>", "…", "  peak  16.52 G at 81 ms", "done after … s"]
    docs.check_quoted(quoted, "run  out/x_20261216_101010\nprogress 1\nprogress 2\n"
                              "  peak   16.52 G at 81 ms\ndone after 0.1 s\n")
    with pytest.raises(AssertionError, match="16.52 G"):
        docs.check_quoted(quoted, "run  out/x_20261216_101010\n  peak  16.54 G at 81 ms\n"
                                  "done after 0.1 s\n")
    with pytest.raises(AssertionError):            # a printed line the quote leaves out
        docs.check_quoted(quoted, "run  out/x_20261216_101010\n  peak  16.52 G at 81 ms\n"
                                  "extra line\ndone after 0.1 s\n")


def test_every_documented_command_has_a_test():
    markers = docs.declared("readme")
    commands = docs.all_commands()
    assert ("./scripts/l7" in [c for _, c in commands])      # the parser sees the README
    assert {p.name for p, _ in commands} > {"README.md", "plugins.md"}   # and docs/
    missing = [f"{p.relative_to(ROOT)}: {c}" for p, c in commands
               if not any(docs.covers(m, c) for m, _ in markers)]
    assert not missing, ("documented commands no test declares with @pytest.mark.readme(...): "
                         + "; ".join(missing))


def test_every_quoted_output_is_checked_by_a_test():
    """A ```text block in README.md or docs/ is a command's output as the docs quote it; the
    section it is in must be declared by a test that compares it with a run."""
    declared = {h for h, _ in docs.declared("quotes")}
    quoted = docs.all_quoted()
    assert quoted
    unchecked = [f"{p.relative_to(ROOT)}: {h}" for p, h in quoted if h not in declared]
    assert not unchecked, "quoted outputs no test checks (@pytest.mark.quotes): " + "; ".join(unchecked)
    for h in declared:
        docs.section(h)                           # a declared section exists


def test_readme_is_short_and_the_repository_self_contained():
    assert len(README.read_text().splitlines()) <= 200
    outside = re.compile(r"SPEC §|\.\./shared|shared/SPEC|shared/seed|\bissue \d+|issue \"")
    hits = []
    code = [p for d in ("atb_neck_ros", "test", "benchmarks", "examples", "config", "scripts")
            for p in sorted((ROOT / d).rglob("*")) if p.is_file()
            and (p.suffix in (".py", ".yaml", ".sh") or p.parent.name == "scripts")
            and p != Path(__file__).resolve()]      # this file spells the pattern out
    for path in [*docs.doc_files(), *code]:
        for k, ln in enumerate(path.read_text().splitlines(), 1):
            if outside.search(ln):
                hits.append(f"{path.relative_to(ROOT)}:{k}: {ln.strip()[:80]}")
    assert not hits, "references outside the repository or to its process history:\n" + \
        "\n".join(hits[:40]) + (f"\n… {len(hits)} in all" if len(hits) > 40 else "")
    for link in re.findall(r"\]\(([^)#]+)\)", "\n".join(p.read_text() for p in docs.doc_files())):
        if not link.startswith(("http://", "https://")):
            assert (ROOT / link).exists() or (ROOT / "docs" / link).exists(), link


def main_command():
    """The README's main command: the first command of its first code block."""
    _, _, body = docs.blocks(README.read_text())[0]
    cmds = [ln.split(" #", 1)[0].strip() for ln in body if ln.strip()]
    return cmds[0]


def _row(out, label):
    m = re.search(rf"^\s+{re.escape(label)}\s{{2,}}(.*)$", out, re.M)
    assert m, f"no row {label!r} in:\n{out}"
    return m.group(1)


def _num(text, unit):
    m = re.search(rf"(-?[0-9.]+) {re.escape(unit)}(?: at (-?[0-9]+) ms)?", text)
    assert m, (text, unit)
    return float(m.group(1)), (float(m.group(2)) if m.group(2) else None)


@pytest.mark.readme("./scripts/l7")
@pytest.mark.quotes("Two commands (a fresh machine with only Python 3.11)")
@needs_suite_venv
def test_main_command_end_to_end():
    """`./scripts/l7` exactly as the README writes it; its figures against the bag itself, the
    offline model and the injury code (the bag is the L7 *reconstruction*)."""
    from atb_neck_ros import bagio, config
    from atb_neck_ros.analysis.evaluation.runs import run
    from atb_neck_ros.injury import dri, tolerance_set
    from atb_neck_ros.model import G
    from atb_neck_ros.model.segments import Segments
    cmd = main_command()
    assert cmd.startswith("./scripts/")
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    p = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=env, capture_output=True, text=True,
                       timeout=600)
    out = p.stdout
    [quoted] = docs.quoted_blocks("Two commands (a fresh machine with only Python 3.11)")
    rec = re.search(r"^\s+recording\s+(\S+)\s+\(rosbag2", out, re.M)
    try:
        assert p.returncode == 0, out[-3000:] + p.stderr[-3000:]
        assert "installing" not in p.stderr            # the venv was up to date: no reinstall
        assert "reconstructed from published peak values" in out
        docs.check_quoted(quoted, out)                 # the README's sample, line for line
        bag = bagio.read_bag(ROOT / "bags" / "l7_drop_10g")
        cfg_path = re.search(r"--config (\S+)", Path(ROOT / cmd).read_text()).group(1)
        cfg = config.load(ROOT / cfg_path)
        t0 = bag.t_zero
        head = bag.get("/head/imu")
        z = head.values["lin"][:, 2]
        pre = z[head.t < t0 - 0.02]
        sigma = float(np.std(np.diff(pre)) / math.sqrt(2))       # white sensor noise, m/s²
        k = int(np.argmax(z))
        # measured peak: read back from the bag
        pred_txt, meas_txt = re.split(r"\s{2,}", _row(out, "head z peak (specific force)"))
        meas, meas_t = _num(meas_txt, "G")
        assert meas == pytest.approx(z[k] / G, abs=0.006)
        assert meas_t == pytest.approx((head.t[k] - t0) * 1e3, abs=0.51)
        # predicted peak: the node steps the same model as the offline run
        off = run(cfg, ROOT / "bags" / "l7_drop_10g")
        zp = off.result.head_fz
        kp = int(np.argmax(zp))
        pred, pred_t = _num(pred_txt, "G")
        assert pred == pytest.approx(zp[kp] / G, abs=0.006)
        # a model fitted to the noise floor (residual σ_r ≤ 1.5 σ, the ladder's completeness
        # criterion) differs from the noisy measured peak by < 4 σ_r with p > 0.999
        assert abs(pred - meas) * G <= 6 * sigma, (pred, meas, sigma / G)
        # the noisy argmax lies where the noise-free curve is within 6 σ of its peak
        near = off.t[zp >= zp[kp] - 6 * sigma]
        assert abs(pred_t - meas_t) <= (near.max() - near.min()) * 1e3 + 1.0
        # RMS error: the sensor noise is not predictable (≥ ~σ), the fit reaches the noise
        rms_txt = _row(out, "head z RMS error")
        rms, _ = _num(rms_txt, "m/s²")
        assert 0.8 * sigma <= rms <= 1.5 * sigma, (rms, sigma)
        n_after = int(np.sum(head.t >= t0 - 1e-9))
        assert f"over {n_after} samples" in rms_txt                    # nothing lost
        n_drive = len(bag.get(cfg.drive_topic))
        assert f"{n_drive} predicted samples" in _row(out, "node outputs")
        # Nij: below the injury limit, in compression–flexion (a drop loads the neck axially)
        nij_txt = _row(out, "peak Nij")
        nij_v, _ = _num(nij_txt, "[1]")
        assert 0.0 < nij_v < 1.0 and "compression–flexion" in nij_txt
        assert nij_v == pytest.approx(float(off.injury["nij"].max()), abs=0.0006)
        # DRI: recomputed from the bag's /seat/imu
        dri_v, _ = _num(_row(out, "DRI (seat IMU)"), "[1]")
        seat = bag.get("/seat/imu")
        assert dri_v == pytest.approx(dri(seat.t, seat.values["lin"][:, 2])[0], abs=0.006)
        assert 0.0 < dri_v < tolerance_set(cfg.tolerance_set).dri_limit
        # axial margin = compression limit − m_head·f_head,z at the peak (Newton on the head;
        # head rotation ≤ 3° and the IMU at the head CG keep this within 3 %)
        axial, _ = _num(_row(out, "min margin, axial force"), "N")
        load = Segments().head_mass * zp[kp]
        limit = tolerance_set(cfg.tolerance_set).compression_limit
        assert axial == pytest.approx(limit - load, abs=0.03 * load)
        for label, unit in (("min margin, shear force", "N"), ("min margin, moment", "N·m"),
                            ("min margin, 1 − Nij", "[1]")):
            v, t_ms = _num(_row(out, label), unit)
            assert math.isfinite(v) and v > 0 and t_ms is not None, label
        one_minus, _ = _num(_row(out, "min margin, 1 − Nij"), "[1]")
        assert one_minus == pytest.approx(1 - nij_v, abs=0.0011)
        # where to go next: the recording exists and the report command is printed exactly
        assert rec and (ROOT / rec.group(1) / "metadata.yaml").is_file()
        assert re.search(rf"atb-neck report \S+ --config {re.escape(cfg_path)} -o \S+\.html",
                         out)
    finally:
        if rec:
            for d in (ROOT / rec.group(1), ROOT / (rec.group(1) + "_logs")):
                shutil.rmtree(d, ignore_errors=True)


@pytest.mark.readme("./scripts/test")
@needs_suite_venv
def test_scripts_test_runs_this_suite():
    """`./scripts/test` (what CI runs): refreshes the venv as a no-op and runs pytest in it;
    here with pytest's --collect-only so it does not run the suite inside the suite."""
    p = subprocess.run(["./scripts/test", "--collect-only", "test/test_readme.py"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "test/test_readme.py::test_scripts_test_runs_this_suite" in p.stdout
    assert "installing" not in p.stderr


def plugin_example():
    """The README's user test: the ```python block of the pytest-plugin section."""
    blocks = [b for p in docs.doc_files() for h, lang, b in docs.blocks(p.read_text())
              if lang == "python" and "pytest" in h.lower()]
    assert blocks, "no ```python block under a docs heading that mentions pytest"
    return "\n".join(blocks[0]) + "\n"


@pytest.mark.readme("pytest")
def test_readme_pytest_example_as_written(tmp_path):
    """The plugin example, copied verbatim to a file and run by pytest in a subprocess (the
    plugin comes from the installed package's pytest11 entry point, nothing from here)."""
    pytest.importorskip("rclpy")
    src = plugin_example()
    assert len(src.strip().splitlines()) <= 12
    cmds = [c for _, c in docs.all_commands() if c.startswith("pytest")]
    assert cmds, "the README says how to run the example"
    args = cmds[0].split()[1:]
    (tmp_path / next(a for a in args if a.endswith(".py"))).write_text(src)
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_DOMAIN_ID", "PYTHONPATH")}
    exe = Path(sys.executable).with_name("pytest")     # the venv's `pytest`, as a user types it
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pytest"]
    p = subprocess.run([*cmd, "-p", "no:cacheprovider", *args],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "1 passed" in p.stdout
