"""head_neck_node: steps the head/neck model once per drive sample, on the sample's stamp.

Subscribes the drive (``drive_topic``, default /seat/imu; reliable while every drive publisher
offers it, best-effort when one does not, so sensor-data publishers match too; switched
without losing a sample: drive_handover.py) and the measured head IMU; publishes predicted/head/imu,
predicted/neck/joint_states, predicted/neck/load, predicted/injury/margin,
predicted/injury/brinkley (Brinkley DR per axis, injury.brinkley), predicted/body (the moving
figure, model/figure.py, ``markers.rate`` figures a second with the measured targets of
head/position and chest/position) (and
predicted/head/residual when measurements arrive), RELIABLE depth 1000, each stamped with the
drive sample's stamp; /diagnostics at 5 Hz. Physics, injury and error figures all come from
the pure-Python core. Effect plugins (docs/design.md §8.1) come from the params file's ``plugins`` key
(paths relative to that file), ``--plugin PATH`` before ``--ros-args``, and the entry points;
their ``effects.<name>.*`` parameters are declared like the built-in ones. Executor:
SingleThreadedExecutor (EventsExecutor measured here did not stop on SIGINT).
"""

from __future__ import annotations

import gc
import math
import sys
import time
from collections import deque

import rclpy
import rclpy.executors
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import MarkerArray

from .. import config as cfgmod
from .. import diagnostics, drive_guard
from ..analysis.evaluation.running_error import RunningError, noise_values
from ..errors import UserError
from ..injury import DRIFilter, margins, tolerance_set
from ..injury.brinkley import LEVELS as BRINKLEY_LEVELS, BrinkleyState
from ..messages import BODY_TOPIC, body_cdr, predicted_fields
from ..model import G, build, figure
from ..model.effects import plugins as plugin_loader
from ..model.simulator import FIELD, Simulator
from . import conversions as conv
from . import data_path, drive_handover, isolation, qos, usage

DRIVE_QOS = qos.BEST_EFFORT
OUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
FULL_QOS_CHECK = 10  # every 10th QoS poll (2 s) reads every drive publisher's QoS
STEP_TIMES = 2000    # step times kept for the diagnostics' mean and p99
# a reliable drive is kept whole: KEEP_ALL holds a backlog instead of overwriting it (with
# KEEP_LAST 1000 a node behind by 1 s on a busy machine lost samples silently)
DRIVE_RELIABLE_QOS = qos.RELIABLE
LIMIT = drive_guard.LIMIT
# measured targets: only the newest few are wanted (a figure is drawn from the latest sample)
POSITION_QOS = QoSProfile(depth=figure.LiveFigure.KEEP,
                          reliability=ReliabilityPolicy.BEST_EFFORT,
                          history=HistoryPolicy.KEEP_LAST)
LEVELS = {diagnostics.OK: DiagnosticStatus.OK, diagnostics.WARN: DiagnosticStatus.WARN,
          diagnostics.ERROR: DiagnosticStatus.ERROR}


class HeadNeckNode(Node):
    def __init__(self, plugins=(), params_dir=None, source="node parameters"):
        super().__init__(cfgmod.NODE_NAME)
        overrides = getattr(self, "_parameter_overrides", {}) or {}
        # plugin effects before any parameter is declared: their effects.<name>.* need them
        plugin_loader.load_entry_points()
        plugin_loader.load_all(plugins)
        if "plugins" in overrides:
            refs = cfgmod.plugin_list(overrides["plugins"].value)
            plugin_loader.load_all([plugin_loader.resolve(r, params_dir) for r in refs])
        # A params file that says anything about the effects defines the model: effects it
        # does not enable are absent (not inherited from the default, l7_fitted.yaml).
        given = any(str(k).startswith("effects.") for k in overrides)
        defaults = cfgmod.to_params(cfgmod.config_for_overrides(given))
        for key, value in defaults.items():
            desc = ParameterDescriptor(dynamic_typing=True, description=cfgmod.describe(key))
            bounds = cfgmod.bounds(key)
            if bounds is not None:          # the effect library's physiological range
                desc.floating_point_range = [FloatingPointRange(
                    from_value=float(bounds[0]), to_value=float(bounds[1]), step=0.0)]
            try:
                self.declare_parameter(key, value, desc)
            except (InvalidParameterValueException, InvalidParameterTypeException):
                given = overrides[key].value if key in overrides else value
                raise UserError(cfgmod.refusal(key, given, source)) from None
        try:
            self.cfg = cfgmod.from_params(self._params(), source)   # UserError: exit 2
        except UserError as e:
            raise UserError(f"{source}: {e}") from None
        self._install(self.cfg)
        self.add_on_set_parameters_callback(self._on_set)
        self.sub_drive, self.drive_reliable, self.drive_conflict = None, None, None
        self.sub_next, self.handover, self.qos_changes = None, drive_handover.Handover(), 0
        self._names_pending = False
        self._match_drive_qos()
        self.create_timer(0.2, self._match_drive_qos)
        self.sub_meas = self.create_subscription(Imu, self.cfg.measured_topic.lstrip("/"),
                                                 self._on_measured_cdr, DRIVE_QOS, raw=True)
        # every reader before the first output: a graph that shows predicted/head/imu shows a
        # node that listens (the test harness's readiness)
        self.sub_pos = [self.create_subscription(
            PointStamped, topic.lstrip("/"), self._position_cb(part), POSITION_QOS, raw=True)
            for part, topic in figure.MEASURED_TOPICS.items()]
        self.pub_imu = self.create_publisher(Imu, "predicted/head/imu", OUT_QOS)
        self.pub_joint = self.create_publisher(JointState, "predicted/neck/joint_states", OUT_QOS)
        self.pub_load = self.create_publisher(WrenchStamped, "predicted/neck/load", OUT_QOS)
        self.pub_margin = self.create_publisher(WrenchStamped, "predicted/injury/margin", OUT_QOS)
        self.pub_resid = self.create_publisher(Imu, "predicted/head/residual", OUT_QOS)
        self.pub_brinkley = self.create_publisher(Vector3Stamped, "predicted/injury/brinkley",
                                                  OUT_QOS)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        # the moving figure (model/figure.py), markers.rate figures a second; the measured
        # targets are read when a figure is due (_body), not in the data path's wait
        self.pub_body = self.create_publisher(MarkerArray, BODY_TOPIC.lstrip("/"), OUT_QOS)
        self.out = conv.OutputCDR()
        self.received = self.rejected = self.dropped = self.resets = 0
        self.rejected_by, self.resets_backwards = {}, 0     # exact counts per reason
        self.step_times = deque(maxlen=STEP_TIMES)
        self.state, self.last_event = "waiting for drive", ""
        self.previous_pass = (0.0, 0, "", None)   # head-z RMS (m/s²), samples, effects,
        #                                           combined error / noise of the last pass
        self.model_changes, self.model_since_ns, self.model_change = 0, 0, ""
        self.pending_change = ""
        self.create_timer(0.2, self._publish_diagnostics)
        self.get_logger().info(f"driving from {self.cfg.drive_topic}; effects: "
                               f"{', '.join(self.cfg.spec.effects) or 'none'}")

    def _match_drive_qos(self):
        """Reliable while every drive publisher offers it (and before any is seen), so no
        sample is lost (best-effort lost 23 of 2000 here), and a publisher this node discovers
        late still delivers what it sent meanwhile (a hand-started run here: the node saw the
        player 2.2 s after it had played, 0 of 895 stepped on); best-effort when one does not
        (a reliable reader does not match a best-effort writer).
        The publisher count is cheap to poll; the QoS of every publisher (a graph query that
        took up to ~0.1 ms per publisher here, in the data path) only when the count changes
        and every FULL_QOS_CHECK-th poll."""
        topic = self.resolve_topic_name(self.cfg.drive_topic.lstrip("/"))
        if self.handover.due() or (self.handover.active and self.sub_next.get_publisher_count()
                                   and not self.sub_drive.get_publisher_count()):
            self._finish_handover()          # (the old one matches none: nothing to overlap)
        count = self.count_publishers(topic)
        self._qos_polls = getattr(self, "_qos_polls", 0) + 1
        if count == getattr(self, "_drive_publishers", None) and \
                self._qos_polls % FULL_QOS_CHECK and not self._names_pending:
            return
        self._drive_publishers = count
        infos = self.get_publishers_info_by_topic(topic)
        reliable = qos.all_reliable(infos, none=True)
        names = [f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos]
        # Endpoints are discovered before the node names (ros_discovery_info): ask again
        # on the next poll until every publisher has a name.
        self._names_pending = any(drive_guard.UNKNOWN_NODE in n for n in names)
        self.drive_conflict = drive_guard.publisher_conflict(topic, names)
        if reliable == self.drive_reliable or self.handover.active:
            return
        profile = DRIVE_RELIABLE_QOS if reliable else DRIVE_QOS
        if self.sub_drive is None:
            self.sub_drive = self.create_subscription(Imu, topic, self._on_drive_cdr, profile,
                                                      raw=True)
        else:       # both until the new one overlaps the old (drive_handover.py)
            self.handover.begin()
            self.sub_next = self.create_subscription(Imu, topic, self._on_drive_next, profile,
                                                     raw=True)
            self.qos_changes += 1
        self.drive_reliable = reliable

    def _on_drive_next(self, data: bytes):
        if self.handover.take_new(data):
            self._finish_handover()

    def _finish_handover(self):
        """The new drive subscription replaces the old; what only it delivered is stepped on."""
        old, self.sub_drive, self.sub_next = self.sub_drive, self.sub_next, None
        self.destroy_subscription(old)
        self.sub_drive.callback = self._on_drive_cdr
        for data in self.handover.finish():
            self._on_drive_cdr(data)

    # -- configuration -------------------------------------------------------------------
    def _params(self, changes=()):
        flat = {name: p.value for name, p in self._parameters.items()
                if name not in ("use_sim_time", "start_type_description_service")}
        for p in changes:
            flat[p.name] = p.value
        return flat

    def _install(self, cfg):
        self.cfg = cfg
        self.sim = Simulator(build(cfg.spec), stepping="compiled")
        self.tol = tolerance_set(cfg.tolerance_set)
        self.dri = DRIFilter()
        self.brinkley = BrinkleyState()
        self.errors = RunningError()
        self.body = figure.LiveFigure(self.sim.model, cfg.markers_rate)
        self.last_t = None
        self.dt_nominal = None
        self.pending = None

    def _on_set(self, params):
        if any(p.name in ("drive_topic", "measured_topic") for p in params):
            return SetParametersResult(successful=False,
                                       reason="topics are fixed at start-up (remap instead)")
        try:
            cfg = cfgmod.from_params(self._params(params), "parameter update")
        except UserError as e:
            return SetParametersResult(successful=False, reason=str(e))
        self.pending = cfg        # takes effect from the next drive sample
        self.pending_change = "; ".join(filter(None, [self.pending_change] + [
            f"{p.name}={p.value}" for p in params]))
        return SetParametersResult(successful=True)

    def warm_up(self):
        """Run the model and the DRI filter once on a resting sample, then forget it: what the
        first sample loads and builds (the equilibrium solver's modules, the DRI's discrete
        update) exists before start-up objects are frozen out of the collector's way."""
        sim = Simulator(self.sim.model, stepping="compiled")   # loads the compiled step
        try:
            for k in range(3):
                sim.step(k * 1e-3, 0.0, 0.0, G)
        except (UserError, ValueError, ZeroDivisionError, OverflowError):
            pass                  # a model without a resting posture: the data path says so
        dri, brinkley = DRIFilter(), BrinkleyState()
        for k in range(3):
            dri.step(k * 1e-3, G)
            brinkley.step(k * 1e-3, 0.0, 0.0, G)

    # -- data path -----------------------------------------------------------------------
    def _keep_pass_error(self):
        if self.errors.n:
            self.previous_pass = (self.errors.rms()[1], self.errors.n,
                                  ",".join(self.cfg.spec.effects), self.errors.over_noise()[1])

    def _reset(self, why):
        self._keep_pass_error()
        self.sim.reset()
        self.dri.reset()
        self.brinkley.reset()
        self.errors.reset()
        self.body.reset()
        self.resets += 1
        self.state, self.last_event = "reset", why

    def _reject(self, reason):
        self.rejected += 1
        self.rejected_by[reason] = self.rejected_by.get(reason, 0) + 1

    def _on_drive_cdr(self, data: bytes):
        """The drive subscription's callback: CDR bytes decoded in place (conversions.py)."""
        if self.handover.active:                 # a QoS change under way
            overlap = self.handover.take_old(data)
            self._step_cdr(data)
            if overlap:
                self._finish_handover()
            return
        if self.handover.after and self.handover.duplicate(data):
            return                               # the old subscription had it
        self._step_cdr(data)

    def _step_cdr(self, data: bytes):
        d = conv.imu_from_cdr(data)
        if d is None:                            # big-endian or odd: rclpy decodes it
            return self._on_drive(deserialize_message(data, Imu))
        self._drive(d[0], d[1], *d[2], d[3][1])

    def _on_drive(self, msg: Imu):
        a = msg.linear_acceleration
        self._drive(msg.header.stamp.sec, msg.header.stamp.nanosec, a.x, a.y, a.z,
                    msg.angular_velocity.y)

    def _drive(self, sec: int, nsec: int, ax: float, ay: float, az: float, wy: float = 0.0):
        """One drive sample: stamp (sec, nanosec), the driven segment's specific force (m/s²)
        and pitch rate (rad/s; followed only with ``drive_rotation``)."""
        tic = time.perf_counter()
        self.received += 1
        t, ns = sec + nsec * 1e-9, sec * 1_000_000_000 + nsec
        if self.pending is not None:
            cfg, self.pending = self.pending, None
            self._keep_pass_error()
            self._install(cfg)
            self.state, self.last_event = "reset", "parameters changed: model rebuilt"
            # where the new model starts, so a recording can be split into passes
            self.model_changes += 1
            self.model_since_ns, self.model_change = ns, self.pending_change
            self.pending_change = ""
        verdict = drive_guard.classify(t, ax, ay, az, self.last_t)
        if verdict in drive_guard.REJECTED:      # NaN/Inf, huge, duplicated stamp
            self._reject(verdict)
            return
        if self.last_t is not None:
            g = drive_guard.gap(t - self.last_t, self.cfg.max_gap, self.dt_nominal)
            self.resets_backwards += g.backwards
            if g.reset:
                self._reset(g.reset)
            self.dropped += g.lost
            self.dt_nominal = g.dt_nominal
        try:
            row = self.sim.step(t, ax, ay, az, wy if self.cfg.drive_rotation else 0.0)
        except (UserError, ValueError, ZeroDivisionError, OverflowError) as e:
            self._reject("model_step")
            self.sim.reset()
            self.last_event = f"model step failed ({e}); reset"
            return
        if not drive_guard.all_finite(row):
            self._reject("non_finite_state")
            self.sim.reset()
            self.last_event = "non-finite model state; reset to equilibrium"
            return
        self.last_t = t
        self.state = "running"
        dri_value = self.dri.step(t, az)
        dr = self.brinkley.step(t, ax, ay, az)        # (DR_x, DR_y, DR_z), injury.brinkley
        fx, fz, my = row[FIELD["neck_fx"]], row[FIELD["neck_fz"]], row[FIELD["neck_my"]]
        ax, sh, mo, nm = margins(fx, fz, my, self.tol)
        margin = (ax, sh, mo, nm, self.tol.dri_limit - dri_value)
        if not (drive_guard.all_finite(margin) and drive_guard.all_finite(dr)):
            self._reject("non_finite_margin")      # never a non-finite number on a topic
            self.dri.reset()
            self.brinkley.reset()
            return
        self.nij = self.tol.nij_limit - nm
        self.margin = margin
        fields = predicted_fields(row, self.margin)
        m_imu, m_joint, m_load, m_margin = self.out.fill(sec, nsec, fields)
        self.pub_imu.publish(m_imu)
        self.pub_joint.publish(m_joint)
        self.pub_load.publish(m_load)
        self.pub_margin.publish(m_margin)
        self.pub_brinkley.publish(self.out.fill_brinkley(sec, nsec, dr))
        active = self.sim.t_on is not None and t >= self.sim.t_on
        res = self.errors.add_predicted(ns, (row[FIELD["head_fx"]],
                                        row[FIELD["head_fz"]], row[FIELD["head_rate"]]), active)
        if res is not None:
            self.pub_resid.publish(self.out.fill_residual(sec, nsec, res))
        self.step_times.append(time.perf_counter() - tic)
        if self.body.due(ns):            # after this sample's outputs: they are not delayed
            self._body(ns, row)

    def _body(self, ns, row):
        """predicted/body at this drive sample: the measured targets queued so far first."""
        for sub in self.sub_pos:
            data_path.drain(sub)
        self.pub_body.publish(body_cdr(ns, self.body.frame(ns, row)))

    def _position_cb(self, part):
        def on_position(data: bytes):
            d = conv.point_from_cdr(data)
            if d is None:
                m = deserialize_message(data, PointStamped)
                d = (m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                     m.point.x, m.point.z)
            if all(map(math.isfinite, d[1:])):
                self.body.measured(part, *d)
        return on_position

    def _on_measured_cdr(self, data: bytes):
        d = conv.imu_from_cdr(data)
        if d is None:
            return self._on_measured(deserialize_message(data, Imu))
        sec, nsec, (ax, _, az), (_, wy, _) = d
        self._measured(sec, nsec, ax, az, wy)

    def _on_measured(self, msg: Imu):
        a, w = msg.linear_acceleration, msg.angular_velocity
        self._measured(msg.header.stamp.sec, msg.header.stamp.nanosec, a.x, a.z, w.y)

    def _measured(self, sec, nsec, ax, az, wy):
        """One measured head sample: specific force x, z (m/s²), pitch rate (rad/s)."""
        if not (math.isfinite(ax) and math.isfinite(az) and math.isfinite(wy)):
            return
        res = self.errors.add_measured(sec * 1_000_000_000 + nsec, (ax, az, wy))
        if res is not None:
            self.pub_resid.publish(self.out.fill_residual(sec, nsec, res))

    def _publish_diagnostics(self):
        # runs in the data path every 0.2 s (≈ 0.2 ms of CPU, bench_node.py --trace): the
        # status and one KeyValue per key are allocated once and refilled
        if not hasattr(self, "_diag"):
            self._diag = (DiagnosticArray(), DiagnosticStatus(
                name=f"atb_neck{diagnostics.STATUS_SUFFIX}", hardware_id="atb_neck_model"), {})
        arr, st, kv_msgs = self._diag
        counts = diagnostics.Counts(
            received=self.received, rejected=self.rejected, dropped=self.dropped,
            resets=self.resets, resets_backwards=self.resets_backwards,
            qos_changes=self.qos_changes, duplicate_skipped=self.handover.skipped,
            rejected_by=self.rejected_by)
        level, msg, kv = diagnostics.status(
            state=self.state, last_event=self.last_event, counts=counts,
            step_times_s=self.step_times, errors=self.errors,
            previous_pass=self.previous_pass,
            noise=noise_values(self.errors, self.previous_pass[3]),
            effects=",".join(self.cfg.spec.effects), drive_topic=self.cfg.drive_topic,
            model_changes=self.model_changes, model_since_ns=self.model_since_ns,
            model_change=self.model_change, t_on=self.sim.t_on, tol=self.tol,
            warn_fraction=self.cfg.warn_fraction, margin=getattr(self, "margin", None),
            nij=getattr(self, "nij", None),
            brinkley_beta=tuple(zip(BRINKLEY_LEVELS, self.brinkley.beta_max.values())),
            drive_conflict=self.drive_conflict)
        level = LEVELS[level]
        st.level, st.message = level, msg
        values = []
        for k, v in kv.items():
            item = kv_msgs.get(k)
            if item is None:
                item = kv_msgs[k] = KeyValue(key=k)
            item.value = str(v)
            values.append(item)
        st.values = values
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [st]
        self.pub_diag.publish(arr)


def _own_args(args):
    """(--plugin values, directory of the last --params-file, that file) from the command
    line."""
    from rclpy.utilities import remove_ros_args
    argv = list(sys.argv if args is None else args)
    plugins = []
    rest = remove_ros_args(argv)[1:]
    while rest:
        a = rest.pop(0)
        if a == "--plugin" and rest:
            plugins.append(rest.pop(0))
        elif a.startswith("--plugin="):
            plugins.append(a.split("=", 1)[1])
    files = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--params-file"]
    from pathlib import Path
    return (plugins, (str(Path(files[-1]).resolve().parent) if files else None),
            files[-1] if files else None)


def main(args=None):
    if usage.wants_help((sys.argv if args is None else args)[1:]):
        print(usage.NODE_USAGE)              # help, not the node: nothing of ROS started
        return 0
    isolation.loopback_default()          # loopback discovery unless the user set a range
    rclpy.init(args=args)
    node = None
    try:
        plugins, params_dir, params_file = _own_args(args)
        node = HeadNeckNode(plugins, params_dir, params_file or "node parameters")
        node.warm_up()
        # start-up objects (rclpy, numpy, scipy, what the first sample loads) out of the
        # collector's way: full collections over them stalled the data path by ~50 ms (p99
        # latency at 1 kHz), and by 250 ms when the first sample imported scipy after it
        gc.collect()
        gc.freeze()
        # SingleThreadedExecutor by measurement: under rclpy.experimental.EventsExecutor this
        # node was still running 3 s after SIGINT (SIGKILL needed), so it is not used; the
        # drive and measured streams bypass its per-wake cost (data_path.py)
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(node)
        data_path.spin(executor, lambda: (node.sub_drive, node.sub_next, node.sub_meas))
    except UserError as e:
        print(f"head_neck_node: error: {e}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # a real failure while the context is up; after Ctrl-C shut the context, a callback
        # that was mid-publish or mid-service raises (RCLError, InvalidHandle): a clean stop
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            try:
                node.destroy_node()
            except Exception:
                if rclpy.ok():
                    raise
        if rclpy.ok():
            rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
