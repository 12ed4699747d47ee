"""`atb-neck play | record | replay | run`: the ROS processes (no physics here)."""

from argparse import RawDescriptionHelpFormatter

from . import options as opt

def cmd_play(a) -> int:
    from ..ros import player
    return player.main(a)


def cmd_record(a) -> int:
    if not a.topics and not a.all:
        from ..errors import UserError
        raise UserError("record: name topics or pass --all")
    from ..ros import recorder
    return recorder.main(a)


def _print_recorded(r) -> None:
    """Per topic "recorded N of M expected"; a shortfall or a child's death is a WARN line."""
    for topic, c in r.topics.items():
        of = f" of {c['expected']} expected" if c["expected"] is not None else ""
        print(f"{topic}: recorded {c['recorded']}{of}")
    for topic, n in r.missing.items():
        print(f"WARN: {topic}: {n} messages missing from the recording")
    for p in r.problems:
        print(f"WARN: {p}")
    if r.missing:
        print(f"WARN: the recording is incomplete (exit code {r.exit_code})")


def cmd_replay(a) -> int:
    import json
    import sys
    from .. import bagio, config
    from ..analysis.recordings.replay_summary import summarize_recording
    from ..errors import UserError
    from ..ros.replay import replay
    from . import format as fmt
    src, cfg = bagio.read_bag(a.bag), config.load(a.config)
    if not a.json:
        print("\n".join(fmt.replay_header(a.bag, src, a.config, cfg, a.output)), flush=True)
    progress = None if a.json else fmt.Progress("replay: node running")
    # with --json, stdout is the JSON alone: the replay's own lines go to stderr
    log = progress.log if progress else (lambda m: print(m, file=sys.stderr, flush=True))
    try:
        r = replay(a.bag, a.config, a.output, a.rate, log=log, progress=progress)
    finally:
        if progress is not None:
            progress.done()
    out, codes = r.out, r.codes
    if not a.json:
        _print_recorded(r)
    try:
        s = summarize_recording(out, cfg.tolerance_set)
    except UserError as e:                    # e.g. no predicted topic recorded at all
        print(f"WARN: no summary: {e}")
        return r.exit_code or 3
    s["recorded"], s["problems"] = r.topics, r.problems
    s["drive_topic"], s["samples_drive"] = cfg.drive_topic, len(src.get(cfg.drive_topic))
    s["exit_codes"] = codes
    if src.custom.get("provenance"):
        s["provenance"] = src.custom["provenance"]
    if a.json:
        print(json.dumps(s, indent=2))
    else:
        print("\n".join(["", *fmt.replay_table(s), *fmt.replay_next(s, a.bag, a.config)]))
    return r.exit_code


def add_commands(sub) -> None:
    s = sub.add_parser("play", help="publish a bag's messages on their timestamps")
    opt.add_bag(s)
    s.add_argument("--rate", type=float, default=1.0,
                   help="playback speed, × real time (default 1; 2 = twice as fast)")
    s.add_argument("--loop", action="store_true", help="play again from the start, until Ctrl-C")
    s.add_argument("--topics", nargs="*", metavar="TOPIC",
                   help="play only these topics (default: all)")
    s.add_argument("--remap", nargs="*", metavar="OLD:=NEW",
                   help="publish topic OLD as NEW, e.g. /seat/imu:=/drive")
    s.add_argument("--start-offset", type=float, default=0.0, help="s into the bag")
    s.add_argument("--delay", type=float, default=0.0, help="s to wait before playing")
    s.add_argument("--clock", action="store_true", help="publish /clock from bag time")
    s.add_argument("--wait-timeout", type=float, default=5.0, help="s to wait for subscribers")
    s.add_argument("--wait-for", nargs="*", metavar="TOPIC=N",
                   help="wait (up to --wait-timeout) for N reliable subscribers on TOPIC")
    s.add_argument("--no-wait", action="store_true",
                   help="play once a subscriber is there, without waiting for discovery to "
                        "settle")
    s.set_defaults(func=cmd_play)
    s = sub.add_parser("record", help="record topics to a rosbag2 MCAP bag")
    s.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="bag directory to write (new)")
    s.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    s.add_argument("--all", action="store_true",
                   help="record every topic seen on the graph (instead of naming them)")
    s.add_argument("--source", metavar="BAG", help="the bag being played: its custom_data "
                   "(provenance, test time zero) is kept in the recording as source.<key>")
    s.add_argument("--meta", action="append", default=[], metavar="KEY=VALUE",
                   help="a custom_data entry for the recording (replay: replay.<key>)")
    s.set_defaults(func=cmd_record)
    s = sub.add_parser("replay", help="node + recorder + player on an isolated domain")
    opt.add_bag(s)
    opt.add_config(s, what=opt.CONFIG_HELP + "; the node's params file")
    s.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="recording to write (new bag directory; logs in DIR_logs)")
    s.add_argument("--rate", type=float, default=1.0,
                   help="playback speed, × real time (default 1)")
    opt.add_json(s)
    s.set_defaults(func=cmd_replay)
    from ..ros.usage import NODE_USAGE
    sub.add_parser("run", help="run head_neck_node (everything after 'run' goes to ROS, "
                   "e.g. --ros-args --params-file CFG)", description=NODE_USAGE,
                   formatter_class=RawDescriptionHelpFormatter)
