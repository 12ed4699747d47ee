"""The public API for effect plugins: everything a plugin imports, and nothing else (docs/design.md §8.1).

A plugin is one Python file (or module) exposing ``EFFECT``. It is loaded from the params file
key ``plugins`` (paths relative to the params file, or module names), ``atb-neck --plugin PATH``
on any command, or the entry-point group ``atb_neck_ros.effects``; from then on it is a
candidate in ``diagnose``/``ladder``, fittable in ``fit``, live-togglable in the node
(``effects.<name>.*`` with its bounds) and shown in reports, like a built-in effect. Its name
may not be a built-in one.

The hooks (all optional; see :class:`Effect`):

``frees``          a coordinate it unlocks: SLIP, NECK_PITCH or HEAD_PITCH;
``force(p)``       -> (coordinate, term(x, x_rate, t, t_on)): a generalised force (N or N·m);
                   coordinate FLEXION: a moment on θ1 + θ2 (head on torso), on both joints;
``drive_filter(p)`` -> DriveFilter: states between the drive and the torso;
``segments(p, seg)`` -> seg: changed mass properties (dataclasses.replace);
``measurement(p)`` -> Measurement: between the body and a sensor, mapping predicted head-IMU
                   channels (SENSOR_CHANNELS) to what the sensor reads, per step with its own
                   state; ``linear_measurement(A, B, C, channels)`` builds one from a
                   state-space model, stepped exactly.

A force effect (a bite bar resisting slip beyond a gap, say)::

    from atb_neck_ros.effects import SLIP, Effect, Param

    def _force(p):
        k, gap = p["k_bite"], p["gap"]
        return SLIP, lambda s, s_rate, t, t_on: -k * (s - gap) if s > gap else 0.0

    EFFECT = Effect(
        name="bite_bar", summary="a bite bar stops the slip beyond a gap",
        reference="my lab notes", absent="k_bite = 0",
        params=(Param("k_bite", "N/m", 2e4, 0.0, 1e5, "bite-bar stiffness"),
                Param("gap", "m", 0.005, 0.0, 0.02, "slip before contact")),
        requires=("slip_joint",), force=_force)

A measurement effect (a first-order lag of the head accelerometer's DAQ channel)::

    from atb_neck_ros.effects import Effect, Param, linear_measurement

    EFFECT = Effect(
        name="daq_lag", summary="the head accelerometer channel lags (RC filter)",
        reference="DAQ data sheet", absent="tau = 0",
        params=(Param("tau", "s", 0.002, 1e-4, 0.02, "filter time constant"),),
        measurement=lambda p: linear_measurement([[-1 / p["tau"]]], [1 / p["tau"]], [1.0],
                                                 ("head_fx", "head_fz")))

The example plugin ``examples/effects/sensor_mount.py`` (a resonant head-IMU mount) is one such
file; ``atb-neck diagnose BAG --config CFG --plugin examples/effects/sensor_mount.py`` tries it.
"""

from .model.effects.base import (COORDINATE_NAMES, FLEXION, HEAD_PITCH, NECK_PITCH,
                                 SENSOR_CHANNELS, SLIP, DriveFilter, Effect, Measurement, Param)
from .model.measurement import base_excited, linear_measurement

__all__ = ["COORDINATE_NAMES", "DriveFilter", "Effect", "FLEXION", "HEAD_PITCH", "Measurement",
           "NECK_PITCH", "Param", "SENSOR_CHANNELS", "SLIP", "base_excited",
           "linear_measurement"]
