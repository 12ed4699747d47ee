"""`atb-neck simulate`: the model offline over a bag's drive topic."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import UserError


def _write_predicted(writer, run):
    """Predicted topics, one message per drive sample, stamped with the drive stamp."""
    from .. import bagio
    from ..analysis.runs import margin_rows
    from ..messages import PREDICTED_TOPICS, predicted_fields
    for topic, mt in PREDICTED_TOPICS.items():
        writer.add_topic(topic, mt)
    marg = margin_rows(run)
    for row, m in zip(run.result.data.tolist(), marg.tolist()):
        t = row[0]
        ns = int(round(t * 1e9))
        f = predicted_fields(row, m)
        lin, ang, quat = f["/predicted/head/imu"]
        writer.write("/predicted/head/imu", PREDICTED_TOPICS["/predicted/head/imu"], ns,
                     bagio.imu_msg(t, "head", lin, ang, quat, orientation_known=True))
        names, pos, vel, eff = f["/predicted/neck/joint_states"]
        writer.write("/predicted/neck/joint_states", "sensor_msgs/msg/JointState", ns,
                     bagio.joint_state_msg(t, names, pos, vel, eff))
        for topic in ("/predicted/neck/load", "/predicted/injury/margin"):
            force, torque = f[topic]
            writer.write(topic, "geometry_msgs/msg/WrenchStamped", ns,
                         bagio.wrench_msg(t, "head", force, torque))


def cmd_simulate(a) -> int:
    from .. import bagio, config
    from ..analysis.runs import run, summary
    cfg = config.load(a.config)
    out = Path(a.output)
    if out.exists():
        raise UserError(f"{out}: already exists; refusing to overwrite")
    r = run(cfg, a.bag, a.drive, keep_raw=True)
    custom = dict(r.bag.custom)
    custom["atb_neck_config"] = str(a.config)
    if r.result.t_on is not None:       # the model's onset, for analysis without the config
        custom["onset_stamp_s"] = repr(r.result.t_on)
    with bagio.BagWriter(out, custom) as w:
        bagio.copy_raw(r.bag, w)
        _write_predicted(w, r)
    s = summary(r)
    s["output"] = str(out)
    if a.json:
        print(json.dumps(s, indent=2))
    else:
        _print_summary(s)
    return 0


def _print_summary(s: dict) -> None:
    ref = s["time_reference"]
    hz, inj = s["head_fz_peak"], s["injury"]
    lines = [
        f"bag {s['bag']}  drive {s['drive_topic']}  config {s['config']}",
        f"head z specific force peak {hz['G']:.2f} G ({hz['G_gravity_removed']:.2f} G "
        f"gravity removed) at {hz['t_ms']:.1f} ms from {ref}",
        f"max neck compression {s['max_compression']['in']:.3f} in "
        f"({s['max_compression']['m'] * 1e3:.1f} mm) at {s['max_compression']['t_ms']:.1f} ms",
        f"max head pitch {s['max_head_pitch_abs_deg']:.2f} deg",
        f"peak Nij {inj['nij_peak']:.3f} ({inj['nij_mode']}) at {inj['nij_t_ms']:.1f} ms; "
        + (f"DRI {inj['dri']:.2f} from {inj['dri_channel']}" if inj["dri"] is not None
           else "DRI n/a"),
        f"min margins: axial {inj['min_margin_axial_N']['value']:.0f} N, moment "
        f"{inj['min_margin_moment_Nm']['value']:.1f} N·m, 1-Nij {inj['min_margin_nij']['value']:.3f}",
    ]
    if s.get("provenance"):
        lines.append(f"note: this bag is {s['provenance']}")
    if s.get("output"):
        lines.append(f"wrote {s['output']}")
    print("\n".join(lines))


def add_commands(sub) -> None:
    s = sub.add_parser("simulate", help="run the model offline over a bag's drive topic")
    s.add_argument("bag")
    s.add_argument("--config", required=True)
    s.add_argument("--drive", help="drive topic (default: the config's drive_topic)")
    s.add_argument("-o", "--output", required=True, help="output bag directory")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")
    s.set_defaults(func=cmd_simulate)
