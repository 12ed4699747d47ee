"""rclpy messages <-> plain numbers (the field layout comes from atb_neck_ros.messages)."""

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import Imu, JointState


def _vec(v, xyz):
    v.x, v.y, v.z = float(xyz[0]), float(xyz[1]), float(xyz[2])


def imu(stamp, fields):
    lin, ang, quat = fields
    m = Imu()
    m.header.stamp, m.header.frame_id = stamp, "head"
    _vec(m.linear_acceleration, lin)
    _vec(m.angular_velocity, ang)
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = map(float, quat)
    m.linear_acceleration_covariance[0] = -1.0      # REP-145: not provided
    m.angular_velocity_covariance[0] = -1.0
    return m


def joint_state(stamp, fields):
    names, pos, vel, eff = fields
    m = JointState()
    m.header.stamp = stamp
    m.name = list(names)
    m.position, m.velocity, m.effort = ([float(x) for x in a] for a in (pos, vel, eff))
    return m


def wrench(stamp, fields, frame="head"):
    force, torque = fields
    m = WrenchStamped()
    m.header.stamp, m.header.frame_id = stamp, frame
    _vec(m.wrench.force, force)
    _vec(m.wrench.torque, torque)
    return m


class OutputMessages:
    """The four predicted messages, allocated once and refilled per sample (rclpy message
    constructors cost more than the model step; publish() serialises immediately)."""

    def __init__(self):
        self.imu, self.joints = Imu(), JointState()
        self.load, self.margin = WrenchStamped(), WrenchStamped()
        self.imu.header.frame_id = self.load.header.frame_id = "head"
        self.margin.header.frame_id = "head"
        self.imu.linear_acceleration_covariance[0] = -1.0
        self.imu.angular_velocity_covariance[0] = -1.0

    def fill(self, stamp, fields):
        m = self.imu
        lin, ang, quat = fields["/predicted/head/imu"]
        m.header.stamp = stamp
        _vec(m.linear_acceleration, lin)
        _vec(m.angular_velocity, ang)
        o = m.orientation
        o.x, o.y, o.z, o.w = quat
        j = self.joints
        names, pos, vel, eff = fields["/predicted/neck/joint_states"]
        j.header.stamp = stamp
        j.name, j.position, j.velocity, j.effort = list(names), list(pos), list(vel), list(eff)
        for w, key in ((self.load, "/predicted/neck/load"),
                       (self.margin, "/predicted/injury/margin")):
            force, torque = fields[key]
            w.header.stamp = stamp
            _vec(w.wrench.force, force)
            _vec(w.wrench.torque, torque)
        return self.imu, self.joints, self.load, self.margin


def msg_class(msgtype: str):
    """The rclpy message class of a ROS type name such as 'sensor_msgs/msg/Imu'."""
    pkg, _, name = msgtype.split("/")
    return getattr(__import__(f"{pkg}.msg", fromlist=[name]), name)


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def dds_env(domain_id: int) -> dict:
    """Environment for a child process that talks DDS on loopback only."""
    import os
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(domain_id)
    return env
