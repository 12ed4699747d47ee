"""`atb-neck simulate`: the model offline over a bag's drive topic."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import UserError
from . import options as opt
from ..topics import SEAT_IMU


BLOCK = 4096          # samples per written chunk: memory stays flat on long bags


def _write_predicted(writer, run, log_offset=0):
    """Predicted topics, one message per drive sample (and predicted/body at the node's
    decimated rate), stamped with the drive stamp and logged
    at the drive's log time (stamp + ``log_offset`` ns); encoded a block of samples at a time
    as CDR arrays (bagio.cdr), the same fields as the node's. Returns ``until(log_ns)``, which
    writes the blocks that start by ``log_ns`` (None: the rest), for ``bagio.copy_topics`` to
    interleave with the input's chunks."""
    import numpy as np

    from .. import bagio
    from ..analysis.evaluation.runs import margin_rows
    from ..bagio import cdr
    from ..messages import BODY_TOPIC, BODY_TYPE, PREDICTED_TOPICS, predicted_fields
    from ..model.effects.base import COORDINATE_NAMES
    zero = (0.0, 0.0, 0.0)
    protos = {"/predicted/head/imu": bagio.imu_msg(0.0, "head", zero, orientation_known=True),
              "/predicted/neck/joint_states": bagio.joint_state_msg(0.0, COORDINATE_NAMES,
                                                                    zero, zero, zero),
              "/predicted/neck/load": bagio.wrench_msg(0.0, "head", zero, zero),
              "/predicted/injury/margin": bagio.wrench_msg(0.0, "head", zero, zero)}
    protos = {k: bagio.samples_like(m, PREDICTED_TOPICS[k], 1) for k, m in protos.items()}
    for topic, mt in PREDICTED_TOPICS.items():
        writer.add_topic(topic, mt)
    marg = margin_rows(run)
    data = run.result.data
    starts = iter(range(0, len(data), BLOCK))
    pending = [next(starts, None)]

    def until(log_ns):
        while pending[0] is not None and (
                log_ns is None or round(data[pending[0], 0] * 1e9) + log_offset <= log_ns):
            block(pending[0])
            pending[0] = next(starts, None)

    def block(a):
        rows = data[a:a + BLOCK]
        n = len(rows)
        ns = np.round(rows[:, 0] * 1e9).astype(np.int64)
        f = predicted_fields(rows.T, marg[a:a + BLOCK].T)

        def cols(values):
            return np.column_stack([np.broadcast_to(v, n) for v in values])
        blocks = []
        for topic, mt in PREDICTED_TOPICS.items():
            s = cdr.repeat(protos[topic], n)
            cdr.set_stamps(s, ns)
            if mt == "sensor_msgs/msg/Imu":
                lin, ang, quat = f[topic]
                s["linear_acceleration"], s["angular_velocity"] = cols(lin), cols(ang)
                s["orientation"] = cols(quat)
            elif mt == "sensor_msgs/msg/JointState":
                _, pos, vel, eff = f[topic]
                s["position"], s["velocity"], s["effort"] = cols(pos), cols(vel), cols(eff)
            else:
                force, torque = f[topic]
                s["force"], s["torque"] = cols(force), cols(torque)
            blocks.append((topic, mt, ns + log_offset, cdr.encode(s)))
        take = body_at[(body_at >= a) & (body_at < a + n)]
        if len(take):
            blocks.append((BODY_TOPIC, BODY_TYPE, ns[take - a] + log_offset,
                           [body[k] for k in take.tolist()]))
        writer.write_arrays(blocks)
    body = _body_figures(run)
    body_at = np.array(sorted(body), np.int64)
    if len(body_at):
        writer.add_topic(BODY_TOPIC, BODY_TYPE)
    return until


def _body_figures(run) -> dict:
    """predicted/body as the node publishes it (model/figure.py, ``markers.rate`` of the
    config): drive row index -> MarkerArray CDR bytes, with the bag's measured targets."""
    import numpy as np

    from .. import bagio
    from ..messages import body_cdr, body_cdr_many
    from ..model import build, figure
    model = build(run.cfg.spec)
    data = run.result.data
    ns = np.round(data[:, 0] * 1e9).astype(np.int64)
    bag = bagio.read_bag(run.bag.path, topics=set(figure.MEASURED_TOPICS.values()))
    measured = {}
    for part, topic in figure.MEASURED_TOPICS.items():
        s = bag.series.get(topic)
        if s is not None and len(s):
            measured[part] = (np.round(s.t * 1e9).astype(np.int64), s.values["point"][:, 0],
                              s.values["point"][:, 2])
    groups = figure.bulk_frames(model, ns, data, run.cfg.markers_rate, measured)
    if groups is None:                  # stamps that go back: figure by figure, as the node
        return {k: body_cdr(ns[k], prims) for k, prims in
                figure.stream_frames(model, ns, data, run.cfg.markers_rate, measured)}
    return {k: b for at, prims in groups
            for k, b in zip(at.tolist(), body_cdr_many(ns[at], prims))}


def cmd_simulate(a) -> int:
    from .. import bagio, config
    from ..analysis.evaluation.runs import run, summary
    cfg = config.load(a.config)
    out = Path(a.output)
    if out.exists():
        raise UserError(f"{out}: already exists; refusing to overwrite")
    drive = a.drive or cfg.drive_topic
    r = run(cfg, a.bag, drive, topics={drive, SEAT_IMU})      # only what the model needs
    custom = dict(r.bag.custom)
    custom["atb_neck_config"] = str(a.config)
    if r.result.t_on is not None:       # the model's onset, for analysis without the config
        custom["onset_stamp_s"] = repr(r.result.t_on)
    with bagio.BagWriter(out, custom) as w:
        # every input topic, chunk by chunk, the predictions interleaved in log time
        bagio.copy_topics(r.bag.path, w, alongside=_write_predicted(
            w, r, bagio.log_offset_ns(r.bag.path, drive)))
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
    b = s.get("brinkley")
    if b is not None:
        lines.append("Brinkley DR x/y/z " + " / ".join(f"{v:+.2f}" for v in b["dr"].values())
                     + " [1], beta low/moderate/high " + " / ".join(
                         f"{v:.3f}" for v in b["beta"].values())
                     + (" (some limits unverified: injury/tolerances.yaml)" if b["unverified"]
                        else ""))
    if s.get("risk"):
        lines.append("injury risk of peak Nij: " + ", ".join(
            f"{k} {v['probability'] * 100:.1f} %" for k, v in s["risk"].items()))
    if s.get("provenance"):
        lines.append(f"note: this bag is {s['provenance']}")
    lines += [f"note: {g['words']} is not in the record: {g['why']}"
              for g in s.get("unmeasured", [])]
    if s.get("output"):
        lines.append(f"wrote {s['output']}")
    print("\n".join(lines))


def add_commands(sub) -> None:
    s = sub.add_parser("simulate", help="run the model offline over a bag's drive topic")
    opt.add_bag(s)
    opt.add_config(s)
    opt.add_drive(s)
    s.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output bag directory (new): the input's topics + predicted/*")
    opt.add_json(s)
    s.set_defaults(func=cmd_simulate)
