"""rosbag2 MCAP bags: reading into time-aligned arrays per topic (``reader``), writing in
log-time order with every CRC (``writer``); cdr (fixed-layout messages as NumPy arrays),
chunks (MCAP chunks in and out as arrays), recover (reindex / reading a recording whose
writer died), passthrough (a bag's topics copied into a writer unchanged), typestore (the
ROS 2 Jazzy message types). Every public name is importable from here; each loads on first
use (``atb_neck_ros.lazy``: the recovery code and the type store only where they are used).
"""

from ..errors import UserError
from ..lazy import exports

_NAMES = {**dict.fromkeys(("cdr", "chunks", "recover"), None),
          **dict.fromkeys(("copy_raw", "copy_topics", "log_offset_ns"), ".passthrough"),
          **dict.fromkeys(("MAX_BAD_FRACTION", "RECONSTRUCTION_NOTE", "Bag", "Series",
                           "read_bag", "read_drive"), ".reader"),
          "TYPESTORE": ".typestore",
          **dict.fromkeys(("LOG_EPOCH_NS", "QOS_RELIABLE", "BagWriter", "header_msg", "imu_msg",
                           "joint_state_msg", "log_offset_for", "point_msg", "samples_like",
                           "wrench_msg", "write_sensor_bag"), ".writer")}
__all__ = ["UserError", *sorted(_NAMES)]
__getattr__, __dir__ = exports(__name__, _NAMES)
