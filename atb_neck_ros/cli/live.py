"""`atb-neck param | watch`: the live loop — change a running node's parameters and watch its
error on /diagnostics (for installs without ``ros2 param`` / ``ros2 topic echo``)."""

from __future__ import annotations

import sys

from ..errors import UserError
from ..model import G
CHANNEL_LABELS = (("head_x", "head x"), ("head_z", "head z"),
                  ("head_pitch_rate", "pitch rate"))


def _ros(fn):
    """Run ``fn()`` inside rclpy init/shutdown; Ctrl-C ends it with exit 0."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    rclpy.init()
    try:
        return fn()
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        rclpy.try_shutdown()


def cmd_param(a) -> int:
    from ..ros.param import ParamClient
    if a.action == "set" and a.value is None:
        raise UserError("param set: give NODE NAME VALUE")
    if a.action != "list" and a.name is None:
        raise UserError(f"param {a.action}: give NODE NAME")

    def go():
        client = ParamClient(a.node)
        try:
            if a.action == "list":
                for name in client.list(a.name):
                    print(name)
            elif a.action == "get":
                print(f"{a.name} = {client.get([a.name])[a.name]!r}")
            else:
                value = client.set(a.name, a.value)
                print(f"set {a.name} = {value!r} on {client.target}")
        finally:
            client.close()
        return 0
    return _ros(go)


def _num(values, key, scale=1.0, fmt=".3f", samples=None):
    """A figure for people, or n/a when unknown (or scored over no samples yet)."""
    v = values.get(key, "")
    if samples is not None and values.get(samples) in ("0", None):
        return "n/a"
    try:
        return format(float(v) / scale, fmt)
    except ValueError:
        return "n/a"


def _q(values, key, unit, scale=1.0, fmt=".3f", samples=None):
    """A figure with its unit, or n/a."""
    v = _num(values, key, scale, fmt, samples)
    return v if v == "n/a" else f"{v} {unit}"


def table(level: int, message: str, v: dict) -> list:
    """The live table (one row per figure, units on every number) for a terminal."""
    from .. import diagnostics as d      # here: the parser and --help import no numpy
    THIS, PREV = d.ERROR_SAMPLES, d.ERROR_SAMPLES_PREVIOUS_PASS   # samples each figure scored
    over = "  ".join(f"{label} {_num(v, f'error_over_noise_{key}', fmt='.2f')}"
                     for key, label in CHANNEL_LABELS)
    return [
        f"state              {v.get(d.STATE, '?')} ({message}); {v.get(d.LAST_EVENT, '')}",
        f"effects            {v.get(d.EFFECTS, '') or 'none'}",
        f"samples            received {v.get(d.SAMPLES_RECEIVED, '?')}, scored this pass "
        f"{v.get(d.ERROR_SAMPLES, '?')}, rejected {v.get(d.SAMPLES_REJECTED, '?')}, dropped "
        f"{v.get(d.SAMPLES_DROPPED, '?')}",
        f"head-z RMS error   this pass {_q(v, d.RMS_ERROR_HEAD_Z, 'G', G, '.4f', THIS)}, "
        f"previous pass {_q(v, d.RMS_ERROR_HEAD_Z_PREVIOUS_PASS, 'G', G, '.4f', PREV)} "
        f"({v.get(d.ERROR_SAMPLES_PREVIOUS_PASS, '?')} samples: "
        f"{v.get(d.EFFECTS_PREVIOUS_PASS, '') or '-'})",
        f"error / noise [1]  {over}  combined {_num(v, 'error_over_noise_combined', fmt='.2f')}"
        f" (previous pass {_num(v, 'error_over_noise_combined_previous_pass', fmt='.2f')})",
        f"Nij (last sample)  {_num(v, d.NIJ)} [1], DRI so far {_num(v, d.DRI, fmt='.2f')} [1]",
        f"margins            axial {_q(v, d.MARGIN_AXIAL_N, 'N', fmt='.0f')}, moment "
        f"{_q(v, d.MARGIN_MOMENT_NM, 'N·m', fmt='.1f')}, 1 − Nij {_num(v, d.MARGIN_NIJ)} [1], "
        f"DRI {_num(v, d.MARGIN_DRI, fmt='.2f')} [1] below the limit",
    ]


def line(level: int, message: str, v: dict) -> str:
    """The same figures on one line (one per update when the output is not a terminal)."""
    from .. import diagnostics as d
    THIS, PREV = d.ERROR_SAMPLES, d.ERROR_SAMPLES_PREVIOUS_PASS
    over = " ".join(f"{key}={_num(v, f'error_over_noise_{key}', fmt='.2f')}"
                    for key, _ in CHANNEL_LABELS)
    return (f"state={v.get(d.STATE, '?')} samples={v.get(d.ERROR_SAMPLES, '?')} "
            f"head_z_rms_G={_num(v, d.RMS_ERROR_HEAD_Z, G, '.4f', THIS)} "
            f"previous_pass_G={_num(v, d.RMS_ERROR_HEAD_Z_PREVIOUS_PASS, G, '.4f', PREV)} "
            f"previous_pass_samples={v.get(PREV, '?')} "
            f"error_over_noise: {over} "
            f"combined={_num(v, 'error_over_noise_combined', fmt='.2f')} "
            f"previous_pass={_num(v, 'error_over_noise_combined_previous_pass', fmt='.2f')} "
            f"nij={_num(v, d.NIJ)} margin_axial_N={_num(v, d.MARGIN_AXIAL_N, fmt='.0f')} "
            f"margin_moment_Nm={_num(v, d.MARGIN_MOMENT_NM, fmt='.1f')} "
            f"margin_dri={_num(v, d.MARGIN_DRI, fmt='.2f')} "
            f"effects={v.get(d.EFFECTS, '') or 'none'}")


def cmd_watch(a) -> int:
    from ..ros.watch import watch
    tty = sys.stdout.isatty() if a.tty is None else a.tty
    shown = {"rows": 0}
    if tty:
        print(f"atb-neck watch: /diagnostics of {a.node} (Ctrl-C to stop)", flush=True)

    def show(level, message, values):
        if tty:
            rows = table(level, message, values)
            up = f"\x1b[{shown['rows']}F" if shown["rows"] else ""
            sys.stdout.write(up + "".join(f"\x1b[2K{r}\n" for r in rows))
            shown["rows"] = len(rows)
        else:
            sys.stdout.write(line(level, message, values) + "\n")
        sys.stdout.flush()
    return _ros(lambda: watch(a.node, show) or 0)


def add_commands(sub) -> None:
    s = sub.add_parser("param", help="list, get or set a running node's parameters "
                       "(= ros2 param list|get|set)")
    s.add_argument("action", choices=("list", "get", "set"), help="list the parameters, get "
                   "one, or set one (a refused value: exit 2 with the reason)")
    s.add_argument("node", help="node name, e.g. atb_neck")
    s.add_argument("name", nargs="?", help="parameter (list: a prefix)")
    s.add_argument("value", nargs="?", help="set: the value, typed as ros2 param set does "
                   "(true/false, integer, float, else string)")
    s.set_defaults(func=cmd_param)
    s = sub.add_parser("watch", help="live table of the node's /diagnostics (state, error this "
                       "and previous pass, error in units of the noise floor, Nij, margins)")
    s.add_argument("--node", default="atb_neck", help="node name (default atb_neck)")
    s.add_argument("--tty", action="store_true", default=None,
                   help="refresh in place even when the output is not a terminal")
    s.set_defaults(func=cmd_watch)
