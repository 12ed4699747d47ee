"""rclpy messages <-> plain numbers (the field layout comes from atb_neck_ros.messages)."""

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import Imu, JointState


def _vec(v, xyz):
    v.x, v.y, v.z = float(xyz[0]), float(xyz[1]), float(xyz[2])


def _head_imu():
    m = Imu()
    m.header.frame_id = "head"
    m.linear_acceleration_covariance[0] = -1.0      # REP-145: not provided
    m.angular_velocity_covariance[0] = -1.0
    return m


def _fill_imu(m, stamp, fields):
    lin, ang, quat = fields
    m.header.stamp = stamp
    _vec(m.linear_acceleration, lin)
    _vec(m.angular_velocity, ang)
    o = m.orientation
    o.x, o.y, o.z, o.w = (float(q) for q in quat)
    return m


class OutputMessages:
    """The four predicted messages, allocated once and refilled per sample (rclpy message
    constructors cost more than the model step; publish() serialises immediately)."""

    def __init__(self):
        self.imu, self.residual, self.joints = _head_imu(), _head_imu(), JointState()
        self.load, self.margin = WrenchStamped(), WrenchStamped()
        self.load.header.frame_id = self.margin.header.frame_id = "head"

    def fill(self, stamp, fields):
        _fill_imu(self.imu, stamp, fields["/predicted/head/imu"])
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

    def fill_residual(self, stamp, res):
        """predicted − measured head: (fx, fz specific force m/s², pitch rate rad/s)."""
        return _fill_imu(self.residual, stamp, ((res[0], 0.0, res[1]), (0.0, res[2], 0.0),
                                                (0.0, 0.0, 0.0, 1.0)))


def msg_class(msgtype: str):
    """The rclpy message class of a ROS type name such as 'sensor_msgs/msg/Imu'."""
    pkg, _, name = msgtype.split("/")
    return getattr(__import__(f"{pkg}.msg", fromlist=[name]), name)


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def dds_env(domain_id: int) -> dict:
    """Environment for a child process on ``domain_id``, loopback-only unless the user set a
    discovery range (see ros/isolation.py)."""
    from .isolation import child_env
    return child_env(domain_id)
