"""Echo node for the latency benchmark: the head_neck_node's I/O path without the model — the
same QoS, the drive taken as CDR bytes in the node's lean wait (ros/data_path.py), the same
four predicted messages packed (conversions.OutputCDR) and published per drive sample."""

import rclpy
import rclpy.executors
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

from atb_neck_ros.messages import COORDINATE_NAMES
from atb_neck_ros.ros import data_path
from atb_neck_ros.ros.conversions import OutputCDR, imu_from_cdr
from atb_neck_ros.ros.node import OUT_QOS

FIELDS = {"/predicted/head/imu": ((0.0, 0.0, 9.8), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
          "/predicted/neck/joint_states": (COORDINATE_NAMES, (0.0,) * 3, (0.0,) * 3,
                                           (0.0,) * 3),
          "/predicted/neck/load": ((0.0,) * 3, (0.0,) * 3),
          "/predicted/injury/margin": ((0.0,) * 3, (0.0,) * 3)}


class Echo(Node):
    def __init__(self):
        super().__init__("atb_neck_echo")
        self.out = OutputCDR()
        self.pubs = [self.create_publisher(c, t, OUT_QOS) for c, t in (
            (Imu, "predicted/head/imu"), (JointState, "predicted/neck/joint_states"),
            (WrenchStamped, "predicted/neck/load"), (WrenchStamped, "predicted/injury/margin"))]
        self.sub = self.create_subscription(Imu, "seat/imu", self.cb, OUT_QOS, raw=True)

    def cb(self, data):
        sec, nsec, (ax, _, az), _ = imu_from_cdr(data)
        FIELDS["/predicted/head/imu"] = ((ax, 0.0, az),) + FIELDS["/predicted/head/imu"][1:]
        for p, m in zip(self.pubs, self.out.fill(sec, nsec, FIELDS)):
            p.publish(m)


def main():
    rclpy.init()
    try:
        echo = Echo()
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(echo)
        data_path.spin(executor, lambda: (echo.sub,))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
