"""atb-neck batch: one JSON per record + results.csv, failures one line each (exit status =
how many), a cache that makes an interrupted batch (SIGKILL, SIGINT) resume without
recomputing, and the same results on a Dask LocalCluster as on the local pool."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from atb_neck_ros import config
from atb_neck_ros.analysis.cohort import batch
from atb_neck_ros.analysis.evaluation.compare import compare
from atb_neck_ros.analysis.evaluation.runs import run

ROOT = Path(__file__).resolve().parents[2]
L7_BAG = ROOT / "bags" / "l7_drop_10g"
HIDDEN = ROOT / "test" / "data" / "hidden"


def _cli(*args, timeout=600, **kw):
    return subprocess.run([sys.executable, "-m", "atb_neck_ros.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=timeout, **kw)


def l7_copies(path: Path, n: int) -> Path:
    """A subjects file listing the L7 reconstruction ``n`` times under distinct names."""
    rel = os.path.relpath(L7_BAG, path.parent)
    recs = "\n".join(f"  - {{bag: {rel}, subject: L7, name: l7_{k:04d}}}" for k in range(n))
    path.write_text(f"subjects: [{{id: L7}}]\nrecords:\n{recs}\n")
    return path


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_l7_subject_file_gives_the_same_figures_as_the_l7_config(tmp_path):
    """config/subjects/l7.yaml through batch = compare of config/l7_fitted.yaml directly."""
    p = _cli("batch", "compare", "config/subjects/l7.yaml", "-o", tmp_path / "b",
             "--config", "config/l7_fitted.yaml", "--jobs", "1", "--json")
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["total"] == summary["ok"] == 1 and summary["failed"] == []
    doc = json.loads((tmp_path / "b" / "records" / "l7_drop_10g.json").read_text())
    want = compare(run(config.load(ROOT / "config/l7_fitted.yaml"), L7_BAG))
    got = doc["result"]["compare"]
    for ch, m in want["channels"].items():
        assert got["channels"][ch]["rms"] == m["rms"], ch
        assert got["channels"][ch]["iso18571"]["overall"] == m["iso18571"]["overall"], ch
    assert doc["provenance"].startswith("reconstructed")
    (row,) = _rows(tmp_path / "b" / "results.csv")
    assert row["status"] == "ok" and row["subject"] == "L7"
    assert float(row["head_fz_rms_m/s²"]) == want["channels"]["head_fz"]["rms"]


def test_a_failed_record_is_one_line_and_the_rest_are_kept(tmp_path):
    broken = tmp_path / "broken_bag"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("not: a bag\n")
    p = _cli("batch", "compare", L7_BAG, broken, "-o", tmp_path / "b", "--jobs", "2",
             "--config", "config/l7_fitted.yaml")
    assert p.returncode == 1, p.stderr               # one record failed
    fails = [ln for ln in p.stderr.splitlines() if ln.startswith("batch: failed")]
    assert len(fails) == 1 and "broken_bag" in fails[0] and "Traceback" not in p.stderr
    rows = {r["record"]: r for r in _rows(tmp_path / "b" / "results.csv")}
    assert rows["l7_drop_10g"]["status"] == "ok" and rows["broken_bag"]["status"] == "failed"
    assert rows["broken_bag"]["error"] and "\n" not in rows["broken_bag"]["error"]
    assert json.loads((tmp_path / "b" / "records" / "broken_bag.json").read_text())[
        "status"] == "failed"


def test_bad_command_line_is_one_line(tmp_path):
    p = _cli("batch", "compare", tmp_path / "nope", "-o", tmp_path / "b")
    assert p.returncode == 2 and "nope" in p.stderr and "Traceback" not in p.stderr
    assert p.stderr.strip().count("\n") == 0


def _wait_for_cache(out: Path, n: int, proc, timeout=300):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if (out / "cache").is_dir() and len(list((out / "cache").glob("*.json"))) >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("batch made no progress")


@pytest.mark.parametrize("sig,jobs", [(signal.SIGKILL, "1"), (signal.SIGINT, "2")])
def test_interrupted_batch_resumes_without_recomputing_and_gives_the_same_table(
        tmp_path, sig, jobs):
    subjects = l7_copies(tmp_path / "s.yaml", 6)
    out = tmp_path / "b"
    args = [sys.executable, "-m", "atb_neck_ros.cli", "batch", "compare", str(subjects),
            "-o", str(out), "--config", "config/l7_fitted.yaml", "--jobs", jobs]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        _wait_for_cache(out, 2, proc)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and "resume" in err
    kept = {p.name for p in (out / "cache").glob("*.json")}
    assert 2 <= len(kept) < 6
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "cache").glob("*.json")}
    p = _cli(*args[3:], timeout=600)
    assert p.returncode == 0, p.stderr
    assert f"{len(kept)} from cache" in p.stderr.splitlines()[-1]
    for name, t in mtimes.items():                       # not recomputed, not rewritten
        assert (out / "cache" / name).stat().st_mtime_ns == t
    fresh = _cli(*args[3:6], "-o", tmp_path / "fresh", *args[8:], timeout=600)
    assert fresh.returncode == 0, fresh.stderr
    assert (out / "results.csv").read_bytes() == (tmp_path / "fresh" / "results.csv").read_bytes()


def test_dask_local_cluster_gives_the_same_results_as_the_local_pool(tmp_path):
    """--dask-local 2 starts a distributed.LocalCluster (processes, 2 workers, 127.0.0.1);
    compare on four records and diagnose on two hidden-effect bags: the same values and
    verdicts, byte for byte in results.csv, as the local pool."""
    subjects = l7_copies(tmp_path / "s.yaml", 4)
    for task, recs in (("compare", [subjects]),
                       ("diagnose", [HIDDEN / "hidden_muscle", HIDDEN / "hidden_none"])):
        cfg = "config/l7_slip.yaml"
        extra = ["--config", cfg, "--drive", "/seat/imu"]
        a = _cli("batch", task, *recs, "-o", tmp_path / f"{task}_pool", "--jobs", "2", *extra)
        b = _cli("batch", task, *recs, "-o", tmp_path / f"{task}_dask", "--dask-local", "2",
                 *extra)
        assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
        assert "dask tcp://127.0.0.1:" in b.stderr
        assert (tmp_path / f"{task}_pool" / "results.csv").read_bytes() == \
            (tmp_path / f"{task}_dask" / "results.csv").read_bytes()
        for f in (tmp_path / f"{task}_pool" / "records").glob("*.json"):
            x = json.loads(f.read_text())
            y = json.loads((tmp_path / f"{task}_dask" / "records" / f.name).read_text())
            for k in ("seconds", "cpu_seconds"):
                x.pop(k), y.pop(k)
            assert x == y, f.name
    rows = {r["record"]: r for r in _rows(tmp_path / "diagnose_dask" / "results.csv")}
    assert rows["hidden_muscle"]["missing_effect"] == "active_muscle"


def test_cache_key_changes_with_config_record_and_code(tmp_path):
    cfg = config.load(ROOT / "config/l7_fitted.yaml")
    (a,) = batch.jobs([str(L7_BAG)], "compare", cfg)
    (b,) = batch.jobs([str(L7_BAG)], "diagnose", cfg)
    other = cfg.with_spec(cfg.spec.with_effect("slip_joint", {"k1": 9000.0, "c1": 262.69}))
    (c,) = batch.jobs([str(L7_BAG)], "compare", other)
    (d,) = batch.jobs([str(l7_copies(tmp_path / "s.yaml", 1))], "compare", cfg)
    assert len({a.key, b.key, c.key, d.key}) == 4
    assert batch.jobs([str(L7_BAG)], "compare", cfg)[0].key == a.key
    assert batch.code_stamp().startswith(__import__("atb_neck_ros").__version__ + "+")


def test_fit_and_ladder_tasks_per_record(tmp_path):
    """fit --params (the named parameters only, with σ) recovers hidden_none's slip joint;
    the ladder adds what hidden_muscle hides. Only the assertions read the test manifest."""
    import yaml
    p = _cli("batch", "fit", HIDDEN / "hidden_none", "-o", tmp_path / "fit", "--config",
             "config/l7_slip.yaml", "--drive", "/seat/imu", "--params",
             "effects.slip_joint.k1", "effects.slip_joint.c1", "--jobs", "1")
    assert p.returncode == 0, p.stderr
    doc = json.loads((tmp_path / "fit" / "records" / "hidden_none.json").read_text())
    params = doc["result"]["parameters"]
    assert set(params) == {"effects.slip_joint.k1", "effects.slip_joint.c1"}
    truth = yaml.safe_load((HIDDEN / "manifest.yaml").read_text())
    assert truth["hidden_none"]["effect"] is None          # l7_slip's own values are the truth
    k1 = params["effects.slip_joint.k1"]
    assert abs(k1["value"] - 8756.34) <= 3 * k1["sigma"] and k1["unit"] == "N/m"
    (row,) = _rows(tmp_path / "fit" / "results.csv")
    assert float(row["effects.slip_joint.k1 [N/m]"]) == k1["value"]
    p = _cli("batch", "ladder", HIDDEN / "hidden_muscle", "-o", tmp_path / "ladder",
             "--config", "config/l7_slip.yaml", "--drive", "/seat/imu", "--jobs", "1")
    assert p.returncode == 0, p.stderr
    (row,) = _rows(tmp_path / "ladder" / "results.csv")
    assert row["added"].split(" + ")[0] == truth["hidden_muscle"]["effect"]
    assert float(row["final_over_floor"]) < float(row["baseline_over_floor"])
    bad = _cli("batch", "compare", HIDDEN / "hidden_none", "-o", tmp_path / "x", "--params",
               "effects.slip_joint.k1")
    assert bad.returncode == 2 and "--params" in bad.stderr


def test_local_cluster_workers_run_without_the_profiler():
    """The LocalCluster the package starts turns the workers' 10 ms statistical profiler off
    (it cost CPU per record against the pool); the workers themselves say so."""
    pytest.importorskip("distributed")
    client, cluster = batch.dask_client(local_workers=1)
    try:
        import dask
        seen = client.run(lambda: dask.config.get("distributed.worker.profile.enabled"))
        assert list(seen.values()) == [False]
        assert dask.config.get("distributed.worker.profile.enabled")   # this process: unchanged
    finally:
        client.close()
        cluster.close()


def test_dask_scheduler_runs_on_an_existing_cluster(tmp_path):
    """--dask-scheduler tcp://HOST:PORT: the work goes to a cluster started elsewhere (here a
    LocalCluster of this test, 2 worker processes on 127.0.0.1), same table as the pool; a
    scheduler that does not answer is one line."""
    distributed = pytest.importorskip("distributed")
    subjects = l7_copies(tmp_path / "s.yaml", 2)
    args = ["--config", "config/l7_fitted.yaml"]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        p = _cli("batch", "compare", subjects, "-o", tmp_path / "d", "--dask-scheduler",
                 cluster.scheduler_address, *args)
        assert p.returncode == 0, p.stderr
        with distributed.Client(cluster) as c:
            assert len(c.scheduler_info()["workers"]) == 2
    q = _cli("batch", "compare", subjects, "-o", tmp_path / "p", "--jobs", "2", *args)
    assert q.returncode == 0, q.stderr
    assert (tmp_path / "d" / "results.csv").read_bytes() == \
        (tmp_path / "p" / "results.csv").read_bytes()
    bad = _cli("batch", "compare", subjects, "-o", tmp_path / "x", "--dask-scheduler",
               "tcp://127.0.0.1:9", *args, timeout=120)
    assert bad.returncode == 2 and "no Dask scheduler at tcp://127.0.0.1:9" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_plugin_effects_reach_the_workers(tmp_path):
    """A config whose plugins key loads the example sensor_mount effect: pool workers (fresh
    processes) load it too, so the records run instead of failing on an unknown effect."""
    import yaml
    plugin = ROOT / "examples" / "effects" / "sensor_mount.py"
    cfg = tmp_path / "mount.yaml"
    cfg.write_text(yaml.safe_dump({"atb_neck": {"ros__parameters": {
        "plugins": [os.path.relpath(plugin, cfg.parent)], "drive_topic": "/seat/imu",
        "effects": {"slip_joint": {"enabled": True, "k1": 8756.34, "c1": 262.69},
                    "slip_hardening": {"enabled": True, "k2": 689476.0},
                    "sensor_mount": {"enabled": True, "omega": 250.0, "zeta": 0.15}}}}}))
    bags = [ROOT / "test" / "data" / "hidden_mount" / n
            for n in ("hidden_mount_40", "hidden_mount_25")]
    p = _cli("batch", "compare", *bags, "-o", tmp_path / "b", "--config", cfg, "--jobs", "2")
    assert p.returncode == 0, p.stderr
    assert all(r["status"] == "ok" for r in _rows(tmp_path / "b" / "results.csv"))


@pytest.mark.parametrize("engine", [["--jobs", "2"], ["--dask-local", "2"]],
                         ids=["pool", "dask"])
def test_ctrl_c_is_the_one_resume_line_without_a_worker_traceback(tmp_path, engine):
    """Ctrl-C at a terminal sends SIGINT to the whole process group: the workers of either
    engine are quiet (no 'Process SpawnPoolWorker-1:', no 'Process Dask Worker process (from
    Nanny): Traceback … KeyboardInterrupt'), the command says it can be resumed, exit 130."""
    if "--dask-local" in engine:
        pytest.importorskip("distributed")
    subjects = l7_copies(tmp_path / "s.yaml", 6)
    out = tmp_path / "b"
    # fits: seconds each, so the signal finds every worker inside a task
    proc = subprocess.Popen([sys.executable, "-m", "atb_neck_ros.cli", "batch", "fit",
                             str(subjects), "-o", str(out), "--config",
                             "config/l7_fitted.yaml", "--params", "effects.slip_joint.k1",
                             "effects.slip_joint.c1", *engine], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)          # its own group, as at a terminal
    try:
        _wait_for_cache(out, 2, proc)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err[-3000:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-3000:]
    assert all(ln.startswith("batch: ") for ln in err.splitlines()), err[-3000:]
    assert "batch: interrupted; finished records are kept in" in err and "resume" in err
