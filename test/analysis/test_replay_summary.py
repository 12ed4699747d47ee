"""The replay summary read from a recording: a recording without a predicted topic's messages
is one UserError sentence, not a traceback."""

import pytest

from atb_neck_ros import bagio
from atb_neck_ros.analysis.replay_summary import summarize_recording
from atb_neck_ros.errors import UserError


def test_a_recording_with_an_empty_predicted_topic_is_a_user_error(tmp_path):
    out = tmp_path / "rec"
    with bagio.BagWriter(out) as w:
        w.add_topic("/predicted/neck/joint_states", "sensor_msgs/msg/JointState")
        w.write("/predicted/head/imu", "sensor_msgs/msg/Imu", 1, bagio.imu_msg(0.0, "head",
                                                                                (0, 0, 9.8)))
    assert len(bagio.read_bag(out).get("/predicted/neck/joint_states")) == 0
    with pytest.raises(UserError, match="no /predicted/neck/joint_states messages"):
        summarize_recording(out)
