"""What the predicted topics carry, as plain numbers (SPEC §6); one mapping for bag and node.

The bag writer (rosbags types) and the node (rclpy types) both fill their messages from
:func:`predicted_fields`, so a recorded ``atb-neck simulate`` bag and the live topics agree.
"""

import math

import numpy as np

from .model.effects.base import COORDINATE_NAMES
from .model.simulator import FIELD

PREDICTED_TOPICS = {
    "/predicted/head/imu": "sensor_msgs/msg/Imu",
    "/predicted/neck/joint_states": "sensor_msgs/msg/JointState",
    "/predicted/neck/load": "geometry_msgs/msg/WrenchStamped",
    "/predicted/injury/margin": "geometry_msgs/msg/WrenchStamped",
}
INPUT_TOPICS = {
    "/seat/imu": "sensor_msgs/msg/Imu",
    "/chest/imu": "sensor_msgs/msg/Imu",
    "/head/imu": "sensor_msgs/msg/Imu",
    "/head/position": "geometry_msgs/msg/PointStamped",
    "/chest/position": "geometry_msgs/msg/PointStamped",
}
_F = FIELD


def predicted_fields(row, margin=(0.0, 0.0, 0.0, 0.0, 0.0)):
    """Field values of the four predicted messages for one model output row.

    ``margin`` = (axial N, shear N, moment N·m, 1 − Nij, DRI limit − DRI) from the injury
    module; the margin wrench is force = (shear, 0, axial), torque = (1 − Nij, moment, DRI).
    Returns a dict topic -> tuple of values, in the layout the message fillers expect:
    imu: (linear_acceleration xyz, angular_velocity xyz, orientation xyzw);
    joint_states: (names, positions, velocities, efforts); wrenches: (force xyz, torque xyz).
    ``row`` may also be the columns of many rows (``data.T``, with ``margin`` likewise): the
    values are then arrays (constants stay scalars), as the bag writer uses it.
    """
    phi = row[_F["head_pitch"]]
    half = 0.5 * phi
    sin, cos = (np.sin, np.cos) if isinstance(phi, np.ndarray) else (math.sin, math.cos)
    imu = ((row[_F["head_fx"]], 0.0, row[_F["head_fz"]]),
           (0.0, row[_F["head_rate"]], 0.0),
           (0.0, sin(half), 0.0, cos(half)))       # rotation φ about +y, head rel. seat
    joints = (COORDINATE_NAMES,
              (row[_F["slip"]], row[_F["theta1"]], row[_F["theta2"]]),
              (row[_F["slip_rate"]], row[_F["theta1_rate"]], row[_F["theta2_rate"]]),
              (row[_F["slip_force"]], row[_F["torque1"]], row[_F["torque2"]]))
    load = ((row[_F["neck_fx"]], 0.0, row[_F["neck_fz"]]), (0.0, row[_F["neck_my"]], 0.0))
    axial, shear, moment, nij_margin, dri_margin = margin
    marg = ((shear, 0.0, axial), (nij_margin, moment, dri_margin))
    return {"/predicted/head/imu": imu, "/predicted/neck/joint_states": joints,
            "/predicted/neck/load": load, "/predicted/injury/margin": marg}
