"""`atb-neck make-bags`, `atb-neck reindex` (the commands that make or mend bags)."""

from pathlib import Path


def cmd_make_bags(a) -> int:
    from ..synth.bags import make_all
    root = Path(a.root)
    path = make_all(root, calibrate=a.calibrate)
    print(f"wrote {path}, {root / 'test' / 'data' / 'hidden'} and "
          f"{root / 'test' / 'data' / 'hidden_mount'}")
    return 0


def cmd_reindex(a) -> int:
    from ..bagio.recover import reindex
    reindex(a.bag)
    return 0


def add_commands(sub) -> None:
    s = sub.add_parser("reindex", help="rebuild metadata.yaml and an indexed MCAP from a "
                       "recording whose writer died (like ros2 bag reindex)")
    s.add_argument("bag", help="bag directory or .mcap file")
    s.set_defaults(func=cmd_reindex)
    s = sub.add_parser("make-bags", help="regenerate the L7 reconstruction and the hidden-effect "
                       "test bags (deterministic, seeded)")
    s.add_argument("--root", default=".", help="package source root (default: .)")
    s.add_argument("--calibrate", action="store_true",
                   help="re-fit the reconstruction to the thesis numbers first (slow)")
    s.set_defaults(func=cmd_make_bags)
