"""What ``head_neck_node`` reports on ``/diagnostics``, as plain data and functions (no rclpy).

The key names are shared by the node (which writes them), ``atb-neck watch`` (which shows
them) and the analysis of a recording (which splits a recording into passes with them).
:func:`status` assembles one status, level, message and key/values in the order the node
publishes them, from the node's counters and latest figures. The level rule: ERROR when a
margin is negative (an injury limit exceeded), when drive samples were lost before the model
or when two publishers share the drive topic; WARN when a margin is below ``warn_fraction``
of its limit; else OK.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

OK, WARN, ERROR = 0, 1, 2          # diagnostic_msgs/DiagnosticStatus levels
STATUS_SUFFIX = ": head/neck model"   # the node's DiagnosticStatus is "<node><STATUS_SUFFIX>"

STATE, LAST_EVENT = "state", "last_event"
SAMPLES_RECEIVED, SAMPLES_REJECTED, SAMPLES_DROPPED = \
    "samples_received", "samples_rejected", "samples_dropped"
SAMPLES_REJECTED_BY = "samples_rejected_"     # + reason (drive_guard verdicts, model_step, ...)
RESETS, RESETS_BACKWARDS = "resets", "resets_backwards"
DRIVE_QOS_CHANGES, SAMPLES_DUPLICATE_SKIPPED = "drive_qos_changes", "samples_duplicate_skipped"
STEP_TIME_MEAN_US, STEP_TIME_P99_US = "step_time_mean_us", "step_time_p99_us"
ERROR_SAMPLES = "error_samples"
RMS_ERROR_HEAD_X, RMS_ERROR_HEAD_Z = "rms_error_head_x_m_s2", "rms_error_head_z_m_s2"
RMS_ERROR_HEAD_PITCH_RATE = "rms_error_head_pitch_rate_rad_s"
PEAK_ERROR_HEAD_Z = "peak_error_head_z_m_s2"
RMS_ERROR_HEAD_Z_PREVIOUS_PASS = "rms_error_head_z_previous_pass_m_s2"
ERROR_SAMPLES_PREVIOUS_PASS = "error_samples_previous_pass"
EFFECTS_PREVIOUS_PASS = "effects_previous_pass"
PEAK_TIME_ERROR_MS = "peak_time_error_ms"
EFFECTS, DRIVE_TOPIC = "effects", "drive_topic"
MODEL_CHANGES, MODEL_SINCE_STAMP_NS, MODEL_CHANGE = \
    "model_changes", "model_since_stamp_ns", "model_change"
ONSET_STAMP_S = "onset_stamp_s"
NIJ, DRI = "nij", "dri"
MARGIN_AXIAL_N, MARGIN_SHEAR_N, MARGIN_MOMENT_NM, MARGIN_NIJ, MARGIN_DRI = \
    "margin_axial_N", "margin_shear_N", "margin_moment_Nm", "margin_nij", "margin_dri"
BRINKLEY_BETA = "brinkley_beta_"              # + Brinkley risk level
DRIVE_PUBLISHERS = "drive_publishers"


@dataclass
class Counts:
    """The node's sample counters since start-up."""

    received: int = 0
    rejected: int = 0
    dropped: int = 0                  # drive samples lost before the model (stamp gaps)
    resets: int = 0
    resets_backwards: int = 0
    qos_changes: int = 0
    duplicate_skipped: int = 0
    rejected_by: dict = field(default_factory=dict)     # reason -> count


def level_of(margin, tol, warn_fraction, dropped, drive_conflict, state) -> tuple:
    """(level, message) of one status. ``margin``: the latest (axial N, shear N, moment N·m,
    1 − Nij, DRI limit − DRI) or None before the first output; ``tol`` its tolerance set."""
    level, message = OK, state
    if margin is not None:
        ax, _, mo, nm, dm = margin
        fracs = (ax / tol.compression_limit, mo / tol.extension_limit, nm / tol.nij_limit,
                 dm / tol.dri_limit)
        if min(fracs) < 0:
            level, message = ERROR, "injury limit exceeded"
        elif min(fracs) < warn_fraction:
            level, message = WARN, "injury margin below warn_fraction"
    if dropped and level != ERROR:
        # a predicted stream with holes: said where the user looks
        level, message = ERROR, (f"{dropped} drive samples lost before the model (gaps in the "
                                 f"drive stamps): the predicted topics miss them")
    if drive_conflict:
        level, message = ERROR, drive_conflict
    return level, message


def status(*, state, last_event, counts: Counts, step_times_s, errors, previous_pass,
           noise, effects, drive_topic, model_changes, model_since_ns, model_change, t_on,
           tol, warn_fraction, margin=None, nij=None, brinkley_beta=(),
           drive_conflict=None) -> tuple:
    """(level, message, key/values) of one ``/diagnostics`` status.

    ``errors``: the running error (analysis.evaluation.running_error.RunningError);
    ``previous_pass``: (head-z RMS m/s², samples, effects, combined error / noise) of the last
    complete pass;
    ``noise``: its noise key/values (running_error.noise_values); ``brinkley_beta``: (level,
    β max) pairs; ``step_times_s``: recent model step times."""
    rms = errors.rms()
    times = np.asarray(step_times_s, float) * 1e6 if len(step_times_s) else np.zeros(1)
    kv = {STATE: state, LAST_EVENT: last_event,
          SAMPLES_RECEIVED: counts.received, SAMPLES_REJECTED: counts.rejected,
          SAMPLES_DROPPED: counts.dropped, RESETS: counts.resets,
          DRIVE_QOS_CHANGES: counts.qos_changes,
          SAMPLES_DUPLICATE_SKIPPED: counts.duplicate_skipped,
          RESETS_BACKWARDS: counts.resets_backwards,
          **{f"{SAMPLES_REJECTED_BY}{k}": v for k, v in sorted(counts.rejected_by.items())},
          STEP_TIME_MEAN_US: f"{times.mean():.1f}",
          STEP_TIME_P99_US: f"{np.percentile(times, 99):.1f}",
          ERROR_SAMPLES: errors.n,
          RMS_ERROR_HEAD_X: f"{rms[0]:.4f}", RMS_ERROR_HEAD_Z: f"{rms[1]:.4f}",
          RMS_ERROR_HEAD_PITCH_RATE: f"{rms[2]:.5f}",
          PEAK_ERROR_HEAD_Z: f"{errors.peak_err[1]:.4f}",
          RMS_ERROR_HEAD_Z_PREVIOUS_PASS: f"{previous_pass[0]:.4f}",
          ERROR_SAMPLES_PREVIOUS_PASS: previous_pass[1],
          EFFECTS_PREVIOUS_PASS: previous_pass[2],
          PEAK_TIME_ERROR_MS: f"{errors.peak_time_error_ms():.1f}",
          EFFECTS: effects, DRIVE_TOPIC: drive_topic,
          MODEL_CHANGES: model_changes, MODEL_SINCE_STAMP_NS: model_since_ns,
          MODEL_CHANGE: model_change,
          ONSET_STAMP_S: "" if t_on is None else repr(t_on)}
    kv.update(noise)
    if margin is not None:
        ax, sh, mo, nm, dm = margin
        kv.update({NIJ: f"{nij:.4f}", DRI: f"{tol.dri_limit - dm:.3f}",
                   MARGIN_AXIAL_N: f"{ax:.1f}", MARGIN_SHEAR_N: f"{sh:.1f}",
                   MARGIN_MOMENT_NM: f"{mo:.2f}", MARGIN_NIJ: f"{nm:.4f}",
                   MARGIN_DRI: f"{dm:.3f}"})
        kv.update({f"{BRINKLEY_BETA}{lv}": f"{b:.4f}" for lv, b in brinkley_beta})
    level, message = level_of(margin, tol, warn_fraction, counts.dropped, drive_conflict,
                              state)
    if drive_conflict:
        kv[DRIVE_PUBLISHERS] = drive_conflict
    return level, message, kv
