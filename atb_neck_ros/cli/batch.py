"""`atb-neck batch (diagnose|ladder|fit|compare) RECORDS... -o DIR`: a thin shell over
atb_neck_ros.analysis.cohort.batch (progress with ETA on stderr, one line per failed record, exit
status = the number of failed records, at most 100)."""

from __future__ import annotations

import json
import sys
from dataclasses import replace

from ..errors import UserError
from . import format as fmt
from . import options as opt


def cmd_batch(a) -> int:
    from .. import config
    from ..analysis.cohort import batch
    cfg = config.load(a.config) if a.config else config.default_config()
    if a.drive:
        cfg = replace(cfg, drive_topic=a.drive)
    if a.params and a.task != "fit":
        raise UserError("--params is for 'batch fit' (the parameters to fit)")
    jobs = batch.jobs(a.records, a.task, cfg, params=a.params or ())
    with batch.engine(a.dask_scheduler, a.dask_local, a.jobs) as (client, engine):
        print(f"batch: {a.task} on {len(jobs)} records with {cfg.source} ({engine}) -> "
              f"{a.output}", file=sys.stderr, flush=True)
        try:
            s = batch.run_batch(jobs, a.output, workers=a.jobs, client=client,
                                progress=fmt.BatchProgress())
        except KeyboardInterrupt:
            print(f"batch: interrupted; finished records are kept in {a.output}/cache: run "
                  "the same command again to resume", file=sys.stderr)
            return 130
    names = ", ".join(n for n, _ in s["failed"][:5]) + (" ..." if len(s["failed"]) > 5 else "")
    print(f"batch: {s['total']} records: {s['ok']} ok, {len(s['failed'])} failed"
          + (f" ({names})" if s["failed"] else "") + f", {s['cached']} from cache, "
          f"{s['computed']} computed in {s['seconds']:.1f} s; wrote {s['csv']} and "
          f"{a.output}/records/", file=sys.stderr)
    if a.json:
        summary = {k: v for k, v in s.items() if k != "results"}
        print(json.dumps({**summary, "failed": [{"record": n, "error": e}
                                                for n, e in s["failed"]]}, indent=2))
    return min(len(s["failed"]), 100)


def add_commands(sub) -> None:
    from ..analysis.cohort.batch import TASKS
    s = sub.add_parser("batch", help="run diagnose, ladder, fit or compare on many records "
                       "(local process pool or Dask), resumable",
                       description="Records are bag directories or subjects files (their "
                       "records run on their subject's segments with the known helmet). "
                       "Writes DIR/records/<name>.json and DIR/results.csv; finished records "
                       "are cached (DIR/cache), so an interrupted batch resumes. Exit status: "
                       "the number of failed records (at most 100).")
    s.add_argument("task", choices=TASKS, help="the command run on every record")
    s.add_argument("records", nargs="+", metavar="RECORDS",
                   help="bag directories and/or subjects files (.yaml)")
    s.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="output directory: results.csv, records/<name>.json, cache/")
    opt.add_config(s, required=False, what=opt.CONFIG_HELP + " (default: the node's default "
                   "config)")
    s.add_argument("--params", nargs="+", metavar="KEY", help="fit: the parameters to fit, "
                   "e.g. effects.slip_joint.k1 (default: every fitted parameter of the config)")
    opt.add_drive(s)
    opt.add_engine(s)
    opt.add_json(s)
    s.set_defaults(func=cmd_batch)
