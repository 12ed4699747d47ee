"""The L7 reconstruction holds every published number, read back from the bag itself
(docs/design.md §4.4; time from impact = custom_data test_time_zero_ns; Z = our z specific force − 1 G).
Peaks are read after SAE J211 CFC 60 filtering (the thesis's data were low-passed at 50 Hz)."""

import numpy as np
import pytest

from atb_neck_ros import bagio, config
from atb_neck_ros.analysis.evaluation.filters import cfc_filter
from atb_neck_ros.analysis.evaluation.runs import run
from atb_neck_ros.model import G

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "l7_drop_10g"
IN = 0.0254


@pytest.fixture(scope="module")
def bag():
    return bagio.read_bag(BAG)


def _peak(s, y, t0):
    y = cfc_filter(y, s.t)
    k = int(np.argmax(y))
    return y[k], (s.t[k] - t0) * 1e3


def test_labelled_as_reconstruction(bag):
    assert "reconstructed from published peak values; not the original recording" in \
        bag.custom["provenance"]
    assert bag.t_zero is not None
    for topic in ("/seat/imu", "/chest/imu", "/head/imu"):
        assert np.median(np.diff(bag.get(topic).t)) == pytest.approx(1e-3, rel=1e-6)
    for topic in ("/head/position", "/chest/position"):
        assert np.median(np.diff(bag.get(topic).t)) == pytest.approx(2e-3, rel=1e-6)


def test_timeline(bag):
    s = bag.get("/seat/imu")
    fz = cfc_filter(s.values["lin"][:, 2], s.t)
    t0 = bag.t_zero
    seated = fz[s.t < s.t[0] + 0.1]
    assert np.all(np.abs(seated / G - 1.0) < 0.1)                    # ≥ 100 ms seated at 1 G
    free = fz[(s.t > t0 - 0.140) & (s.t < t0 - 0.005)]
    assert np.all(np.abs(free / G) < 0.1)                             # 145 ms free fall
    assert s.t[-1] - t0 >= 0.4 + 0.15                                 # ≥ 400 ms after the pulse


@pytest.mark.parametrize("topic,target,tol", [("/seat/imu", 10.0, 0.3),
                                              ("/chest/imu", 11.26, 0.2)])
def test_seat_and_chest_peaks(bag, topic, target, tol):
    s = bag.get(topic)
    v, _ = _peak(s, s.values["lin"][:, 2], bag.t_zero)
    assert v / G - 1 == pytest.approx(target, abs=tol)


@pytest.mark.parametrize("axis,target,t_ms,tol,ttol", [
    (2, 15.66, 81, 0.3, 2), (0, 2.43, 61, 0.3, 5), (1, 2.76, 111, 0.3, 5)])
def test_head_peaks(bag, axis, target, t_ms, tol, ttol):
    s = bag.get("/head/imu")
    v, t = _peak(s, s.values["lin"][:, axis], bag.t_zero)
    g = v / G - (1 if axis == 2 else 0)
    assert g == pytest.approx(target, abs=tol)
    assert t == pytest.approx(t_ms, abs=ttol)


def test_head_rotation_from_gyro(bag):
    s = bag.get("/head/imu")
    rate = s.values["ang"][:, 1]
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(s.t))])
    assert np.degrees(np.abs(angle).max()) == pytest.approx(2.86, abs=0.3)


@pytest.mark.parametrize("topic,target,t_ms", [("/head/position", 1.585, 94),
                                                ("/chest/position", 0.544, 86)])
def test_displacements(bag, topic, target, t_ms):
    s = bag.get(topic)
    z = s.values["point"][:, 2]
    z0 = np.interp(bag.t_zero, s.t, z)
    v, t = _peak(s, z0 - z, bag.t_zero)                    # downward displacement from impact
    assert v / IN == pytest.approx(target, abs=0.1 if "head" in topic else 0.05)
    assert t == pytest.approx(t_ms, abs=5)


def _model(name):
    return run(config.load(ROOT / "config" / f"{name}.yaml"), BAG)


def _z_peak(r):
    k = int(np.argmax(r.result.head_fz))
    return r.result.head_fz[k] / G - 1, (r.t[k] - r.t_ref) * 1e3


def test_thesis_model_iii():
    r = _model("l7_slip")
    g, t = _z_peak(r)
    assert g == pytest.approx(15.01, abs=0.4) and t == pytest.approx(80, abs=3)
    assert r.result.slip.max() / IN == pytest.approx(1.2, abs=0.15)
    assert np.all(r.result.head_pitch == 0.0)


def test_thesis_model_ii():
    r = _model("l7_ball_socket_stiff")
    g, t = _z_peak(r)
    assert g == pytest.approx(12.04, abs=1.5) and t == pytest.approx(76, abs=10)
    # ATB joint angles: from the upright reference posture
    assert np.degrees(np.abs(r.result.head_pitch).max()) == pytest.approx(4.45, abs=2)


def test_thesis_model_i():
    r = _model("l7_ball_socket_gebod")
    assert np.degrees(np.abs(r.result.head_pitch).max()) == pytest.approx(75, abs=15)
    early = (r.t - r.t_ref) < 0.070
    assert np.all(r.result.head_fz[early] / G - 1 < 8.0)


def test_mask_fiducial_geometry_is_the_models(bag):
    """The bag's mask displacement (/head/position) is what the model's mask geometry
    (segments.IMU_TO_MASK_TARGET, the one the head_disp comparison reads) gives on the
    generator's truth run: RMS within the photogrammetry noise (σ 0.2 mm; 0.196 mm here),
    where a target 1 cm further forward or back is told apart (0.50 mm). (Its height is
    barely seen at 2.86° of head rotation: 2 cm higher moved the RMS by 0.007 mm.)"""
    from atb_neck_ros.model.chain import mask_target_z
    from atb_neck_ros.model.segments import IMU_TO_MASK_TARGET
    from atb_neck_ros.synth import l7
    from atb_neck_ros.synth.bags import MASK_TARGET
    t, _, r, chest_disp, _ = l7.truth(l7.CALIBRATED)
    k0 = int(np.searchsorted(t, l7.T_IMPACT))
    s = bag.get("/head/position")
    measured = MASK_TARGET[2] - s.values["point"][:, 2]             # down +, from impact
    tb = s.t - s.t[0]

    def rms_off(offset):
        z = mask_target_z(r.head_dz, r.head_pitch, offset)
        return float(np.sqrt(np.mean((np.interp(tb, t, chest_disp - (z - z[k0]))
                                      - measured) ** 2)))

    assert rms_off(None) < 0.25e-3
    dx, dz = IMU_TO_MASK_TARGET
    assert rms_off((dx - 0.01, dz)) > 0.4e-3 and rms_off((dx + 0.01, dz)) > 0.4e-3


def test_generator_is_deterministic(tmp_path):
    """make-bags writes the same samples again (seeded): the committed bag is reproducible."""
    from atb_neck_ros.synth.bags import make_l7
    make_l7(tmp_path / "again")
    a, b = bagio.read_bag(BAG), bagio.read_bag(tmp_path / "again")
    for topic in ("/seat/imu", "/chest/imu", "/head/imu"):
        assert np.array_equal(a.get(topic).values["lin"], b.get(topic).values["lin"])
