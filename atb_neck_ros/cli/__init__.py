"""The ``atb-neck`` command: each subcommand is a small function returning an exit code.

Subcommands live in one module per subject (``model``: simulate; ``ros``: run, play, record,
replay; ``live``: param, watch; ``analysis``: compare, diagnose, fit, report, ladder; ``data``:
make-bags), each with an ``add_commands(sub)``. User errors print one line ``atb-neck: error: ...`` and exit 2;
``--debug`` shows tracebacks.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import UserError

SUBJECTS = ("model", "ros", "live", "analysis", "data")


def build_parser() -> argparse.ArgumentParser:
    import importlib
    p = argparse.ArgumentParser(prog="atb-neck", description="ATB slip-joint head/neck model "
                                "on ROS 2: simulate, play, record, replay, compare, diagnose.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in SUBJECTS:
        importlib.import_module(f"{__name__}.{name}").add_commands(sub)
    return p


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["run"]:                 # everything after 'run' belongs to ROS
        from ..ros import node
        return node.main(["head_neck_node", *argv[1:]])
    parser = build_parser()
    a = parser.parse_args(argv)
    try:
        return a.func(a)
    except UserError as e:
        if a.debug:
            raise
        print(f"atb-neck: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("atb-neck: interrupted", file=sys.stderr)
        return 130
