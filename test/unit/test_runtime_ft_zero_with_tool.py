"""F/T readings with a tool on and ft_tool_compensation: the reading is the sensor's offset plus
the tool's weight as the sensor sees it at the tick's q; the intake subtracts the weight (f = 0
for any orientation), and the readings ~/zero_ft_sensor averages are compensated too, so the
bias it takes is the offset alone (not the weight at the zeroing posture): after zeroing the
force stays 0 at every posture, no jump.  Without the compensation the bias takes the weight at
the zeroing posture, and at another posture the force is the difference."""

import numpy as np

from ddarm_idic.core.payload import Payload, PayloadCarrier, tool_wrench_in_frame
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.runtime.gain_staging import PayloadRamp
from ddarm_idic.runtime.wrench_intake import WrenchIntake

TOOL = Payload(1.5, (0.0, 0.0, 0.05), (0.0019, 0.0019, 0.0012, 0.0, 0.0, 0.0))
OFFSET = np.array([0.7, -0.4, 1.1, 0.02, -0.01, 0.03])
POSTURES = [np.array([0.0, -0.26, 0.0, -1.65, 0.0, 1.39, 0.79]),
            np.array([0.5, -0.6, 0.3, -2.0, 1.2, 1.0, -0.4])]


def readings(arm, intake, q, count=25, sign=-1.0):
    """Feed ``count`` raw readings of a sensor reporting the force on itself at q."""
    force, torque = tool_wrench_in_frame(arm, q, arm.ee_frame_id, TOOL)
    raw = OFFSET + sign * np.concatenate((force, torque))
    out = None
    for k in range(count):
        out = intake.force("panda_hand_tcp", raw[:3], raw[3:], k, q, k)
    return out


def test_zeroing_with_the_tool_on_takes_the_offset_only():
    arm = load_named_arm("panda", "pose")
    ramp = PayloadRamp(PayloadCarrier(arm), TOOL)
    intake = WrenchIntake(arm, "on_sensor", tool=ramp, tool_compensation=True)
    intake.set_bias(OFFSET)
    for q in POSTURES:
        f, why = readings(arm, intake, q)
        assert why is None and np.abs(f).max() < 1e-12
    intake.set_bias([0.0] * 6)
    readings(arm, intake, POSTURES[0])
    bias, frame, count = intake.bias_from_recent()
    np.testing.assert_allclose(bias, OFFSET, atol=1e-12)
    intake.set_bias(bias)
    for q in POSTURES:
        assert np.abs(readings(arm, intake, q)[0]).max() < 1e-12


def test_without_compensation_the_bias_keeps_the_zeroing_postures_weight():
    arm = load_named_arm("panda", "pose")
    ramp = PayloadRamp(PayloadCarrier(arm), TOOL)
    intake = WrenchIntake(arm, "on_sensor", tool=ramp, tool_compensation=False)
    readings(arm, intake, POSTURES[0])
    intake.set_bias(intake.bias_from_recent()[0])
    assert np.abs(readings(arm, intake, POSTURES[0])[0]).max() < 1e-12
    f = readings(arm, intake, POSTURES[1])[0]
    assert np.linalg.norm(f[:3]) > 1.0  # the weight's turn in the sensor frame shows up
