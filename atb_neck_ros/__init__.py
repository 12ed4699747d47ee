"""atb_neck_ros: the ATB slip-joint head/neck model of a seated pilot, live on ROS 2.

Layout: ``model/`` (chain, joint laws, integrator, ``effects/``), ``injury/`` (Nij, DRI,
tolerance sets), ``analysis/`` (metrics, diagnosis, fitting, reports), ``bagio`` (rosbag2
MCAP), ``config`` (ROS 2 parameter YAML), ``ros/`` (node, player, recorder, replay) and
``cli`` (the ``atb-neck`` command). Only ``ros/`` imports rclpy.
"""

__version__ = "0.1.0"
