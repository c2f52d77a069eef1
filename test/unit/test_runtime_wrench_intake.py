"""runtime.wrench_intake: f of eq. 28 from a wrench reading: bias subtracted in the sensor frame,
the sign convention applied, rotated into the base frame (an independent derivation of the
rotation: ee_link of this planar arm is the base rotated about z by q1 + q2 + q3); a rejected
reading falls back to the last valid force while it is young enough (stamp ages, no wall time),
an old one gives f = 0; the bias is the mean of the recent readings."""

import math

import numpy as np

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.runtime.wrench_intake import BIAS_SAMPLES, WrenchIntake

Q = np.array([1.4265, -2.1990, -1.1685])
MS = 1_000_000


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def test_sign_bias_and_rotation():
    arm = load_arm_model()
    reading = np.array([40.0, -15.0, 2.0])
    bias = np.array([1.0, 2.0, 2.0, 0.1, 0.2, 0.3])
    for sign, factor in (("on_environment", 1.0), ("on_sensor", -1.0)):
        intake = WrenchIntake(arm, sign, bias)
        f, why = intake.force("ee_link", reading, (0.0, 0.0, 0.0), 10 * MS, Q, 10 * MS)
        assert why is None
        want = factor * rot_z(Q.sum()) @ (reading[:2] - bias[:2])
        np.testing.assert_allclose(f, want, atol=1e-12)
    f, _ = WrenchIntake(arm).force("base_link", reading, (0.0, 0.0, 0.0), 0, Q, 0)
    np.testing.assert_allclose(f, reading[:2], atol=1e-12)  # base frame: as is


def test_rejected_readings_fall_back_by_stamp_age():
    arm = load_arm_model()
    intake = WrenchIntake(arm, max_age_ns=50 * MS)
    good, _ = intake.force("base_link", (30.0, 0.0, 0.0), (0.0, 0.0, 0.0), 100 * MS, Q, 100 * MS)
    f, why = intake.force("base_link", (math.nan, 0.0, 0.0), (0.0, 0.0, 0.0), 120 * MS, Q, 120 * MS)
    assert why.kind == "non-finite" and "the last valid force" in why.why
    np.testing.assert_array_equal(f, good)
    f, why = intake.force("camera_link", (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 140 * MS, Q, 140 * MS)
    assert why.kind == "frame" and "unknown frame 'camera_link'" in why.why
    np.testing.assert_array_equal(f, good)
    # 60 ms after the last valid one (limit 50 ms of stamp time): f = 0
    f, why = intake.force("", (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 160 * MS, Q, 160 * MS)
    assert "f = 0" in why.why and not f.any()


def test_an_old_valid_reading_gives_zero_force():
    arm = load_arm_model()
    intake = WrenchIntake(arm, max_age_ns=50 * MS)
    f, why = intake.force("base_link", (30.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0, Q, 51 * MS)
    assert why.kind == "old" and not f.any()
    f, why = intake.force("base_link", (30.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0, Q, 50 * MS)
    assert why is None and f[0] == 30.0


def test_bias_is_the_mean_of_the_recent_readings_of_the_newest_frame():
    arm = load_arm_model()
    intake = WrenchIntake(arm)
    assert intake.bias_from_recent()[0] is None
    intake.force("base_link", (100.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0, Q, 0)  # another frame
    for k in range(BIAS_SAMPLES - 1):
        intake.force("ee_link", (1.0 + k, 2.0, 3.0), (0.0, 0.0, 0.5), 0, Q, 0)
    bias, frame, count = intake.bias_from_recent()
    assert frame == "ee_link" and count == BIAS_SAMPLES - 1
    np.testing.assert_allclose(bias, [1.0 + (BIAS_SAMPLES - 2) / 2, 2.0, 3.0, 0.0, 0.0, 0.5])
    intake.set_bias(bias)
    f, _ = intake.force("ee_link", bias[:3], (0.0, 0.0, 0.0), 0, Q, 0)
    np.testing.assert_allclose(f, 0.0, atol=1e-12)  # zeroed: the same reading gives no force
