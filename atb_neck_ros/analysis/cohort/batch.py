"""Many records at once: one task (diagnose, ladder, fit, compare) per record, on a local
process pool or a Dask distributed cluster, with a result cache that makes a batch resumable.

Pipeline: :func:`jobs` turns the command line's records (bag directories, or subjects files
whose records carry their subject's segments and known helmet, ``model/subjects.py``) into
:class:`Job` s; :func:`run_record` (a plain function, what every engine runs) does one job and
never raises: a failure is a result with ``status: failed`` and one line of error;
:func:`run_batch` skips jobs whose result is cached, sends the rest to the engine, stores each
result as it arrives (``DIR/cache/<key>.json``, written atomically), then writes
``DIR/records/<name>.json`` and ``DIR/results.csv`` in the jobs' order. Effect plugins
loaded where the jobs were made are loaded in each worker too. The cache key is the record (its name,
the bytes of its bag, its subject and helmet), the task, the full config (every parameter)
and the package (version and a hash of its sources), so an interrupted batch (SIGINT or
SIGKILL) reruns only what had not finished, and gives the same table.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path

from ... import __version__
from ...errors import UserError
from ...jsondoc import plain

TASKS = ("diagnose", "ladder", "fit", "compare")
CACHE_FORMAT = "atb-neck batch/1"
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class Job:
    """One record and what to do with it (picklable: it travels to the workers)."""

    name: str
    bag: str                  # absolute path of the bag directory
    task: str
    cfg: object               # config.Config with the record's segments
    subject: str | None = None
    helmet: dict | None = None
    params: tuple = ()        # fit: the parameters to fit (effects.<name>.<param>); () = all
    plugins: tuple = ()       # effect plugins loaded where the job was made: loaded again there
    key: str = ""             # cache key (set by jobs())


# -- the records --------------------------------------------------------------------------
def _is_subjects_file(arg: str) -> bool:
    return arg.endswith((".yaml", ".yml")) and Path(arg).is_file()


def jobs(records, task: str, cfg, params=()) -> list:
    """Jobs for the command line's records: a bag directory is one record run with ``cfg``; a
    subjects file gives its records, each with ``cfg`` on its subject's segments with the
    known helmet folded in. ``params``: what ``fit`` fits (default: every fitted parameter of
    the enabled effects). UserError for an unknown task or parameter, a missing bag or a
    repeated name."""
    from ... import config as cfgmod
    from ...model import subjects as subjmod
    if task not in TASKS:
        raise UserError(f"batch: unknown task {task!r} (tasks: {', '.join(TASKS)})")
    out, seen = [], set()
    for arg in records:
        if _is_subjects_file(arg):
            sf = subjmod.load(arg)
            items = []
            for rec in sf.records:
                seg = subjmod.record_segments(sf.subjects[rec.subject], rec)
                rcfg = replace(cfgmod.with_segments(cfg, seg),
                               source=f"{cfg.source} + {Path(arg).name}:{rec.subject}")
                items.append(Job(rec.name, str(rec.bag), task, rcfg, rec.subject, rec.helmet))
        else:
            p = Path(arg)
            items = [Job(p.name if p.is_dir() else p.stem, str(p.resolve()), task, cfg)]
        for job in items:
            if not Path(job.bag).exists():
                raise UserError(f"batch: {job.bag}: bag not found (record {job.name})")
            if job.name in seen:
                raise UserError(f"batch: record name {job.name!r} appears twice (records are "
                                "named by their bag directory, or by 'name:' in a subjects "
                                "file)")
            seen.add(job.name)
            out.append(job)
    if not out:
        raise UserError("batch: no records (give bag directories or subjects files)")
    if params:
        named_params(cfg.spec, params)              # a bad name fails before any record runs
    from ...model.effects import plugins as plugin_loader
    loaded = tuple(plugin_loader.SOURCES.values())  # --plugin, the config's, entry points
    return [replace(j, params=tuple(params), plugins=loaded, key=cache_key(j)) for j in out]


def named_params(spec, keys) -> list:
    """(effect, Param) pairs of ``effects.<name>.<param>`` keys (the ``effects.`` prefix may be
    left out); UserError unless each names a parameter of an enabled effect."""
    from ...model.effects import REGISTRY
    out = []
    for key in keys:
        parts = key.replace("effects.", "", 1).split(".")
        if len(parts) != 2 or parts[0] not in spec.effects:
            raise UserError(f"--params {key}: not a parameter of an enabled effect")
        try:
            out.append((parts[0], REGISTRY[parts[0]].param(parts[1])))
        except KeyError:
            raise UserError(f"--params {key}: {parts[0]} has no parameter {parts[1]!r}") \
                from None
    return out


_BAG_HASHES: dict = {}


def _bag_digest(path: str) -> str:
    """sha256 over a bag directory's files (names and bytes), once per path per process."""
    if path not in _BAG_HASHES:
        h = hashlib.sha256()
        p = Path(path)
        files = sorted(p.iterdir()) if p.is_dir() else [p]
        for f in files:
            if f.is_file():
                h.update(f.name.encode())
                with open(f, "rb") as fh:
                    for chunk in iter(lambda: fh.read(1 << 20), b""):
                        h.update(chunk)
        _BAG_HASHES[path] = h.hexdigest()
    return _BAG_HASHES[path]


_CODE_STAMP = None


def code_stamp() -> str:
    """The package version plus a hash of its Python sources: a changed analysis is a new
    key even before the version number moves."""
    global _CODE_STAMP
    if _CODE_STAMP is None:
        h = hashlib.sha256(__version__.encode())
        root = Path(__file__).resolve().parents[1]
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
        _CODE_STAMP = f"{__version__}+{h.hexdigest()[:16]}"
    return _CODE_STAMP


def cache_key(job: Job) -> str:
    from ... import config as cfgmod
    doc = {"format": CACHE_FORMAT, "code": code_stamp(), "task": job.task, "name": job.name,
           "bag": _bag_digest(job.bag), "subject": job.subject, "helmet": job.helmet,
           "params": list(job.params),
           "config": cfgmod.to_params(job.cfg), "drive": job.cfg.drive_topic}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=repr).encode()).hexdigest()


# -- one record ---------------------------------------------------------------------------
def _task_compare(r, job):
    from ..evaluation.compare import compare
    from ..evaluation.runs import summary
    c = compare(r)
    s = summary(r)
    row = {"head_fz_peak_G_gravity_removed": s["head_fz_peak"]["G_gravity_removed"],
           "max_compression_m": s["max_compression"]["m"], "nij_peak": s["injury"]["nij_peak"],
           "dri": s["injury"]["dri"]}
    for ch, m in c["channels"].items():
        row[f"{ch}_rms_{m['unit']}"] = m["rms"]
        row[f"{ch}_peak_error_pct"] = m["peak_error_pct"]
        row[f"{ch}_iso18571"] = m["iso18571"]["overall"]
    return {"compare": c, "summary": s}, row


def _task_diagnose(r, job):
    from ..identification.diagnosis import diagnose
    from ..identification.results import diagnose_doc
    doc = diagnose_doc(r, diagnose(r, workers=1))
    v, cands = doc["verdict"], doc.get("candidates") or []
    row = {"missing_effect": v["missing_effect"] or "", "confidence": v["confidence"],
           "best_candidate": cands[0]["effect"] if cands else "",
           "best_delta_bic": cands[0]["delta_bic"] if cands else None}
    return doc, row


def _task_ladder(r, job):
    from ..identification.ladder import ladder, ladder_doc
    # the diagnoses in-process: the records are the parallel axis, and a pool inside a pool
    # worker (daemonic, as Dask's are) is refused
    steps = ladder(r, workers=1)
    doc = ladder_doc(steps)
    row = {"added": " + ".join(st["added"] for st in steps[1:]),
           "steps": len(steps) - 1,
           "baseline_over_floor": steps[0]["combined_over_floor"],
           "final_over_floor": steps[-1]["combined_over_floor"]}
    return doc, row


def _task_fit(r, job):
    from ..identification.fitting import fit, free_params, make_problem
    problem = make_problem(r)
    free = named_params(r.cfg.spec, job.params) if job.params else free_params(r.cfg.spec)
    f = fit(problem, r.cfg.spec, free, starts=3, probes=10, coarse=False)
    unc = f.uncertainty()
    params = {}
    row = {"residual_rms_over_noise": f.rms, "success": bool(f.success)}
    for name, p in free:
        key = f"effects.{name}.{p.name}"
        sigma = unc.get(f"{name}.{p.name}")
        params[key] = {"value": float(f.spec.effects[name][p.name]), "sigma": sigma,
                       "unit": p.unit, "on_bound": key in f.on_bound()}
        row[f"{key} [{p.unit}]"] = params[key]["value"]
        row[f"{key} sigma [{p.unit}]"] = sigma
    cov = f.covariance()
    return {"parameters": params, "residual_rms_over_noise": f.rms, "n": f.n,
            "success": bool(f.success),
            # SI, in the order of "parameters": what a population model (two-stage) needs
            "covariance": None if cov is None else cov.tolist()}, row


def _task_predict(r, job):
    """How well the job's config predicts the record (no fitting): head z specific force
    RMS error over the fit window and the head z peaks (G, gravity removed). The light
    comparison a population's leave-one-subject-out check runs many times."""
    import numpy as np
    from ...model import G
    from ..evaluation.channels import channels
    from ..identification.fitting import WINDOW
    ch = channels(r)["head_fz"]
    sel = (ch.t >= r.t_ref + WINDOW[0]) & (ch.t <= r.t_ref + WINDOW[1])
    err = ch.predicted[sel] - ch.measured[sel]
    row = {"head_fz_rms_G": float(np.sqrt(np.mean(err * err)) / G),
           "head_fz_peak_measured_G": float(ch.measured[sel].max() / G - 1.0),
           "head_fz_peak_predicted_G": float(ch.predicted[sel].max() / G - 1.0)}
    return dict(row), row


RUNNERS = {"compare": _task_compare, "diagnose": _task_diagnose, "ladder": _task_ladder,
           "fit": _task_fit, "predict": _task_predict}   # predict: for population (no CLI task)


def _one_line(e: BaseException) -> str:
    msg = str(e).strip().splitlines()[0] if str(e).strip() else ""
    return msg if isinstance(e, UserError) else f"{type(e).__name__}: {msg}"


def run_record(job: Job) -> dict:
    """Run one job; never raises. Returns {name, key, task, status ("ok" | "failed"),
    error (one line or None), row (flat values for results.csv), result (the task's JSON),
    seconds (wall), cpu_seconds (this process's CPU: what a loaded machine does not inflate)}."""
    from ..evaluation.runs import run
    t0, c0 = time.perf_counter(), time.process_time()
    head = {"name": job.name, "key": job.key, "task": job.task, "bag": job.bag,
            "subject": job.subject, "helmet": job.helmet, "config": job.cfg.source}
    try:
        if job.plugins:                 # a fresh worker process knows only the built-ins
            from ...model.effects import plugins as plugin_loader
            plugin_loader.load_all(job.plugins)
        r = run(job.cfg, job.bag)
        result, row = RUNNERS[job.task](r, job)
        out = {**head, "status": "ok", "error": None, "row": plain(row),
               "result": plain(result)}
        if r.reconstruction:
            out["provenance"] = r.reconstruction
    except Exception as e:           # noqa: BLE001 - one record's failure is its result
        out = {**head, "status": "failed", "error": _one_line(e), "row": {}, "result": None}
    out["seconds"] = time.perf_counter() - t0
    out["cpu_seconds"] = time.process_time() - c0
    return out


# -- engines ------------------------------------------------------------------------------
@contextlib.contextmanager
def _workers_ignore_sigint():
    """Worker processes started inside this block ignore SIGINT: a Ctrl-C reaches the whole
    process group, and only this process should answer it (the command's one line about
    resuming), not every worker with a KeyboardInterrupt traceback. An ignored disposition
    survives exec, and Python (and asyncio, in a Dask worker) then installs no
    KeyboardInterrupt handler. A Ctrl-C while the workers start is lost (a second works)."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, saved)


def _local(todo, workers):
    """Results in completion order from a local process pool (terminated on interrupt)."""
    import multiprocessing as mp
    if workers <= 1:
        for job in todo:
            yield run_record(job)
        return
    # one BLAS/OpenMP thread per worker (what Dask's nanny sets too): the records are the
    # parallel axis, and N workers × N library threads oversubscribe the cores
    saved = {k: os.environ.get(k) for k in THREAD_VARS}
    os.environ.update({k: "1" for k in THREAD_VARS if k not in os.environ})
    try:
        with _workers_ignore_sigint():                      # children take both
            pool = mp.get_context("spawn").Pool(workers)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
    try:
        yield from pool.imap_unordered(run_record, todo, chunksize=1)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def dask_client(scheduler=None, local_workers=None):
    """A distributed Client: to ``scheduler`` (tcp://HOST:PORT), or to a new LocalCluster of
    ``local_workers`` single-threaded worker processes on loopback. Returns (client, cluster
    or None); UserError when dask is not installed or the scheduler does not answer."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UserError("batch: the dask engine needs 'dask' and 'distributed' "
                        "(pip install -r requirements.txt)") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as e:
            raise UserError(f"batch: no Dask scheduler at {scheduler} ({_one_line(e)})") \
                from None
    import dask
    # the workers' statistical profiler samples every thread every 10 ms, GIL held: on this
    # CPU-bound Python work it cost CPU per record against the local pool (docs/subjects.md)
    with dask.config.set({"distributed.worker.profile.enabled": False}), \
            _workers_ignore_sigint():
        cluster = LocalCluster(n_workers=local_workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


@contextlib.contextmanager
def engine(scheduler=None, local_workers=None, jobs=None):
    """(client or None, description) of the engine a command asked for: a Dask client
    (:func:`dask_client`) when ``scheduler`` or ``local_workers`` is given, else the local
    pool of ``jobs`` processes; the client and any LocalCluster are closed on exit."""
    if not (scheduler or local_workers):
        yield None, f"local pool, {jobs or 'all'} processes"
        return
    client, cluster = dask_client(scheduler, local_workers)
    try:
        yield client, f"dask {client.scheduler.address}"
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _dask(todo, client):
    from distributed import as_completed
    futures = [client.submit(run_record, job, key=f"atb-neck-{job.key}", pure=False)
               for job in todo]
    try:
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.cancel([f for f in futures if not f.done()])


# -- the batch ----------------------------------------------------------------------------
def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _record_doc(res: dict) -> dict:
    return {k: v for k, v in res.items() if k not in ("row", "key")}


def run_batch(job_list, out_dir, workers=None, client=None, progress=None) -> dict:
    """Run ``job_list`` into ``out_dir`` (module docstring). ``client``: a Dask Client (else
    the local pool of ``workers`` processes, default all cores). ``progress(done, total,
    failed, cached, rate_per_min, eta_s, last)``. Returns {total, ok, failed: [(name,
    error)], cached, computed, seconds, csv, results (run_record's dicts, in job order)}."""
    out = Path(out_dir)
    (out / "records").mkdir(parents=True, exist_ok=True)
    (out / "cache").mkdir(exist_ok=True)
    progress = progress or (lambda *a: None)
    results, todo = {}, []
    for job in job_list:
        c = out / "cache" / f"{job.key}.json"
        if c.exists():
            try:
                results[job.name] = json.loads(c.read_text())
                continue
            except (OSError, json.JSONDecodeError):
                pass                 # a torn entry (cannot happen with os.replace): rerun
        todo.append(job)
    cached = len(results)
    t0 = time.perf_counter()
    total, done, failed = len(job_list), cached, 0
    progress(done, total, failed, cached, None, None, None)
    engine = _dask(todo, client) if client is not None else \
        _local(todo, workers or os.cpu_count() or 1)
    for res in engine:
        results[res["name"]] = res
        if res["status"] == "ok":          # a failure is not cached: the next run retries it
            _write_atomic(out / "cache" / f"{res['key']}.json", json.dumps(res))
        done += 1
        failed += res["status"] != "ok"
        dt = time.perf_counter() - t0
        rate = (done - cached) / dt * 60.0 if dt > 0 else None
        eta = (total - done) / (rate / 60.0) if rate else None
        progress(done, total, failed, cached, rate, eta, res)
    for job in job_list:
        _write_atomic(out / "records" / f"{job.name}.json",
                      json.dumps(_record_doc(results[job.name]), indent=2) + "\n")
    csv_path = write_table([results[j.name] for j in job_list], out / "results.csv")
    bad = [(r["name"], r["error"]) for r in (results[j.name] for j in job_list)
           if r["status"] != "ok"]
    return {"total": total, "ok": total - len(bad), "failed": bad, "cached": cached,
            "computed": total - cached, "seconds": time.perf_counter() - t0,
            "csv": str(csv_path), "results": [results[j.name] for j in job_list]}


def write_table(rows, path) -> Path:
    """results.csv: record, subject, task, status, error, then the task's columns (the union,
    in first-seen order); the same rows give the same bytes."""
    cols = ["record", "subject", "task", "status", "error"]
    extra = []
    for r in rows:
        for k in r["row"]:
            if k not in extra:
                extra.append(k)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols + extra)
        for r in rows:
            w.writerow([r["name"], r["subject"] or "", r["task"], r["status"],
                        r["error"] or ""] + [_cell(r["row"].get(k)) for k in extra])
    os.replace(tmp, path)
    return path


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v
