"""`atb-neck make-bags`, `atb-neck reindex` (the commands that make or mend bags)."""

import json
import sys
from pathlib import Path

from . import options as opt


def cmd_make_bags(a) -> int:
    if a.cohort:
        from ..synth.cohort import SYNTHETIC_NOTE, make_cohort
        manifest = make_cohort(a.cohort, seed=a.seed,
                               progress=lambda m: print(f"make-bags: {m}", file=sys.stderr,
                                                        flush=True))
        print(f"wrote {manifest} and its bags ({SYNTHETIC_NOTE})")
        return 0
    from ..synth.bags import make_all
    root = Path(a.root)
    path = make_all(root, calibrate=a.calibrate)
    print(f"wrote {path}, {root / 'test' / 'data' / 'hidden'} and "
          f"{root / 'test' / 'data' / 'hidden_mount'}")
    return 0


def cmd_reindex(a) -> int:
    """Mend the recording, then say per topic what it holds and its gaps (a predicted topic
    against the drive samples it answers): exit 3 when predictions are missing."""
    from .. import bagio
    from ..analysis.recordings import stamp_gaps
    from ..analysis.recordings.recording import recording_gaps
    from ..bagio.recover import reindex
    from ..messages import PREDICTED_TOPICS
    reindex(a.bag)
    report = recording_gaps(bagio.read_bag(a.bag, recorded_order=True))
    for name, g in sorted(report.items()):
        if name != "_drive":
            print(f"reindex: {name}: {g.describe()}")
    lines = stamp_gaps.missing_lines(report, "reindex", PREDICTED_TOPICS)
    print("\n".join(lines) if lines else "", end="\n" if lines else "")
    return 3 if lines else 0


def cmd_import(a) -> int:
    from ..importers import import_record
    s = import_record(a.src, a.output, a.map, a.gravity, a.rate)
    if a.json:
        print(json.dumps(s, indent=2))
        return 0
    print(f"imported {s['format']} record {a.src} -> {s['output']}: {s['samples']} samples at "
          f"{s['rate_hz']} Hz on {', '.join(s['topics'])}")
    tz = s.get("test_time_zero_ns")
    print(f"map: {s['map']}; axes {s['axes']}; test time zero "
          + (f"{int(tz) * 1e-6:.1f} ms into the bag ({s['test_time_zero']})" if tz else
             "not in the record (tools use onset)"))
    for d in s["decisions"]:
        print(f"  {d}")
    from ..importers.checks import line
    for c in s.get("checks", []):
        print(line(c))
    return 1 if any(not c["passed"] for c in s.get("checks", [])) else 0


def _add_import(sub) -> None:
    s = sub.add_parser("import", help="a lab record (ISO-MME, TDMS, CSV) -> a bag with the "
                       "contract topics (SAE J211 axes -> REP-103, SI units, gravity, one rate)",
                       description="Import a lab record. A map (YAML) names channels: "
                       "'axes: sae_j211|rep103', optional 'time_zero_s', 'time_column', "
                       "'time_unit', and 'channels: [{source, topic, field, unit, sign}]'; a "
                       "kinematic map's channels carry kind, axis, frame, gravity and "
                       "relative_to, and the import prints its checks (docs/import.md). "
                       "ISO-MME records import without a map (the channel codes say it).")
    s.add_argument("src", help=".mme file, its directory or zip; .tdms; .csv")
    s.add_argument("-o", "--output", required=True, help="bag directory to write")
    s.add_argument("--map", help="channel map YAML")
    s.add_argument("--gravity", choices=("auto", "included", "removed"), default="auto",
                   help="are the accelerations specific force (included) or kinematic "
                        "(removed)? auto: from the pre-impact levels of seat/chest z")
    s.add_argument("--rate", type=float, help="output rate, Hz (default: the drive channel's)")
    opt.add_json(s)
    s.set_defaults(func=cmd_import)


def add_commands(sub) -> None:
    _add_import(sub)
    s = sub.add_parser("reindex", help="rebuild metadata.yaml and an indexed MCAP from a "
                       "recording whose writer died (like ros2 bag reindex)")
    s.add_argument("bag", help="bag directory or .mcap file")
    s.set_defaults(func=cmd_reindex)
    s = sub.add_parser("make-bags", help="regenerate the L7 reconstruction and the hidden-effect "
                       "test bags (deterministic, seeded)")
    s.add_argument("--root", default=".", help="package source root (default: .)")
    s.add_argument("--calibrate", action="store_true",
                   help="re-fit the reconstruction to the thesis numbers first (slow)")
    s.add_argument("--cohort", metavar="DIR", help="instead: write a SYNTHETIC nine-subject "
                   "cohort (subjects.yaml, bags/, a test-only truth.yaml) to DIR")
    s.add_argument("--seed", type=int, default=21, help="the cohort's seed (default 21)")
    s.set_defaults(func=cmd_make_bags)
