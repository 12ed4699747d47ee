"""The equations are written once: a one-line change of an effect's force law (its module's
``law``) changes the compiled path and the Python path alike, the compiled kernel's on-disk
cache included (it is keyed by the sources it compiles)."""

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

import atb_neck_ros
from atb_neck_ros.model import ModelSpec, build, simulate
from test.conftest import haversine_drive

SPEC = {"slip_joint": {"k1": 8756.34, "c1": 262.690}, "head_pitch": {
    "S1": 40.0, "S2": 0.0, "S3": 0.0, "S4": 1.0, "S5": 1.0, "V1": 0.5, "V2": 0.0, "V3": 0.1}}

RUN = textwrap.dedent("""
    import sys
    import numpy as np
    from atb_neck_ros.model import ModelSpec, build, kernel, simulate
    d = np.load(sys.argv[1] + "/drive.npy")
    t, f = d[:, 0], np.ascontiguousarray(d[:, 1:])
    model = build(ModelSpec(eval(sys.argv[2])))
    assert kernel.supports(model)
    np.save(sys.argv[1] + "/compiled.npy", simulate(model, t, f).data)
    np.save(sys.argv[1] + "/python.npy", simulate(model, t, f, stepping="python").data)
""")


def _run_changed(tmp_path, old, new):
    pkg = Path(atb_neck_ros.__file__).parent
    copy = tmp_path / "src" / "atb_neck_ros"
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    law = copy / "model" / "effects" / "slip_joint.py"
    text = law.read_text()
    assert text.count(old) == 1
    law.write_text(text.replace(old, new))
    env = {"PYTHONPATH": str(tmp_path / "src"), "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PATH": "/usr/bin:/bin"}
    subprocess.run([sys.executable, "-c", RUN, str(tmp_path), repr(SPEC)], env=env,
                   check=True, timeout=600, cwd=tmp_path)
    return np.load(tmp_path / "compiled.npy"), np.load(tmp_path / "python.npy")


def test_a_one_line_change_of_a_force_law_changes_every_path(tmp_path):
    t, f = haversine_drive(seated_until=0.05, x_frac=0.3, t_end=0.2)
    np.save(tmp_path / "drive.npy", np.column_stack([t, f]))
    compiled, python = _run_changed(tmp_path, "return -(k1 * s + c1 * s_rate)",
                                    "return -(2.0 * k1 * s + c1 * s_rate)")
    doubled = {**SPEC, "slip_joint": {"k1": 2 * 8756.34, "c1": 262.690}}
    want = simulate(build(ModelSpec(doubled)), t, f).data
    scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
    assert np.all(np.abs(compiled - want) <= 1e-9 * scale)
    assert np.all(np.abs(python - want) <= 1e-9 * scale)
    unchanged = simulate(build(ModelSpec(SPEC)), t, f).data
    assert np.abs(compiled - unchanged).max() > 1e-3 * np.abs(unchanged).max()
