"""Echo node for the latency benchmark: the head_neck_node's I/O (same QoS, same four
predicted messages filled and published per drive sample), without the model."""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import Imu, JointState

from atb_neck_ros.ros.conversions import OutputMessages
from atb_neck_ros.ros.node import OUT_QOS

FIELDS = {"/predicted/head/imu": ((0.0, 0.0, 9.8), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
          "/predicted/neck/joint_states": (("a", "b", "c"), (0.0,) * 3, (0.0,) * 3, (0.0,) * 3),
          "/predicted/neck/load": ((0.0,) * 3, (0.0,) * 3),
          "/predicted/injury/margin": ((0.0,) * 3, (0.0,) * 3)}


class Echo(Node):
    def __init__(self):
        super().__init__("atb_neck_echo")
        self.out = OutputMessages()
        self.pubs = [self.create_publisher(c, t, OUT_QOS) for c, t in (
            (Imu, "predicted/head/imu"), (JointState, "predicted/neck/joint_states"),
            (WrenchStamped, "predicted/neck/load"), (WrenchStamped, "predicted/injury/margin"))]
        self.create_subscription(Imu, "seat/imu", self.cb, OUT_QOS)

    def cb(self, msg):
        a = msg.linear_acceleration
        FIELDS["/predicted/head/imu"] = ((a.x, 0.0, a.z),) + FIELDS["/predicted/head/imu"][1:]
        for p, m in zip(self.pubs, self.out.fill(msg.header.stamp, FIELDS)):
            p.publish(m)


def main():
    rclpy.init()
    try:
        rclpy.spin(Echo())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
