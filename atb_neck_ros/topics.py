"""The topic names of the package's contract (docs/design.md §3), each written once here.

Plain strings, importing nothing: the parser, the config and the importers read them without
loading the model. ``messages`` maps them to their message types.
"""

SEAT_IMU = "/seat/imu"              # drive: the seat's IMU (specific force, pitch rate)
CHEST_IMU = "/chest/imu"            # drive: T1's IMU, when the torso is the driven segment
HEAD_IMU = "/head/imu"              # measured: the head's IMU
HEAD_POSITION = "/head/position"    # measured: the head's displacement (a record's)
CHEST_POSITION = "/chest/position"  # measured: T1's displacement (a record's)
DRIVES = (SEAT_IMU, CHEST_IMU)
