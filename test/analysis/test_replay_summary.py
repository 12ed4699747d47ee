"""The replay summary read from a recording: a recording without a predicted topic's messages
is one UserError sentence, not a traceback."""

import pytest

from atb_neck_ros import bagio
from atb_neck_ros.analysis.recordings.replay_summary import summarize_recording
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


def test_the_summary_is_the_recordings_own_analysis_with_the_configured_tolerances(
        tmp_path, monkeypatch):
    """On a recording of one simulated pass, the replay summary's figures are those of the
    config's run (the same model, margins, Nij, DRI) to 1e-9, and its injury figures follow
    the tolerance set it is given (limits from injury/tolerances.yaml, none typed here)."""
    from dataclasses import replace
    from pathlib import Path

    from atb_neck_ros import config
    from atb_neck_ros.analysis.evaluation.runs import run, summary
    from atb_neck_ros.cli import main
    from atb_neck_ros.injury import tolerance_set
    from atb_neck_ros.model import G
    root = Path(__file__).resolve().parents[2]
    cfg = config.load(root / "config" / "l7_fitted.yaml")
    rec = tmp_path / "rec"
    assert main(["simulate", str(root / "bags" / "l7_drop_10g"), "--config",
                 str(root / "config" / "l7_fitted.yaml"), "-o", str(rec)]) == 0
    want = summary(run(cfg, root / "bags" / "l7_drop_10g"))
    s = summarize_recording(rec, cfg.tolerance_set)
    assert s["time_reference"] == "impact"
    assert s["predicted_head_z_peak_G"] == pytest.approx(want["head_fz_peak"]["m_s2"] / G,
                                                         rel=1e-9)
    for key in ("min_margin_axial_N", "min_margin_shear_N", "min_margin_moment_Nm",
                "min_margin_nij"):
        assert s[key]["value"] == pytest.approx(want["injury"][key]["value"], rel=1e-9), key
        assert s[key]["t_ms"] == pytest.approx(want["injury"][key]["t_ms"], abs=1e-6), key
    assert s["nij_peak"]["value"] == pytest.approx(want["injury"]["nij_peak"], rel=1e-9)
    assert s["dri"] == pytest.approx(want["injury"]["dri"], rel=1e-9)
    assert s["dri_limit"] == tolerance_set(cfg.tolerance_set).dri_limit
    # a stricter set (test-only: a lower compression limit and DRI limit)
    from atb_neck_ros.injury.tolerances import tolerance_sets
    base = tolerance_set(cfg.tolerance_set)
    monkeypatch.setitem(tolerance_sets(), "test_strict", replace(
        base, name="test_strict", compression_limit=base.compression_limit - 1000.0,
        dri_limit=base.dri_limit - 3.0))
    o = summarize_recording(rec, "test_strict")
    assert o["dri_limit"] == base.dri_limit - 3.0 and o["dri"] == s["dri"]
    assert o["min_margin_axial_N"]["value"] == pytest.approx(
        s["min_margin_axial_N"]["value"] - 1000.0, rel=1e-9)
