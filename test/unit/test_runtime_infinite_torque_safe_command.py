"""runtime.control_loop: a finite state whose torque overflows to +-inf (no NaN) gets the safe
command, like a NaN torque: the torque limits must not turn an infinite torque into a full-limit
command.  The state: q' ~ 1e154 rad/s, finite, whose C(q, q') q' overflows."""

import numpy as np

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.runtime.command_shaper import CommandShaper
from ddarm_idic.runtime.control_loop import ControlLoop
from ddarm_idic.runtime.latency import StatePredictor
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner
from ddarm_idic.runtime.safe_command import SafeCommand

Q0 = np.array([1.4264724902, -2.1990380616, -1.1684603069])
OVERFLOWING = np.array([1.1765955347847645e153, 1.1968565159904818e153, 1.166356796975472e154])
ORDER = [2, 0, 1]


def loop_with(arm, safe_kind):
    return ControlLoop(arm, IdicController(arm), ReferenceJoiner(2), CommandShaper(ORDER, 0.004),
                       SafeCommand(arm, safe_kind, [10.0, 5.0, 1.0]), StatePredictor(arm))


def test_infinite_torque_gives_the_safe_command():
    arm = load_arm_model(gravity=[0.0, -9.81, 0.0])  # gravity in the plane: hold is not zero
    zero = np.zeros(2)
    hold = TaskReference(end_effector_position(arm, Q0), zero, zero)
    with np.errstate(all="ignore"):
        out = IdicController(arm).compute(Q0, OVERFLOWING, zero, hold, False)
    assert np.isinf(out.tau_unclipped).any() and not np.isnan(out.tau_unclipped).any()
    assert np.isfinite(out.tau).all()  # what the clip to the limits makes of it

    for kind in ("zero_torque", "hold"):
        loop = loop_with(arm, kind)
        with np.errstate(all="ignore"):
            result = loop.tick(Q0, OVERFLOWING, zero, 0)
        assert result.failure is not None and result.failure.startswith("non-finite"), result.failure
        want = SafeCommand(arm, kind, [10.0, 5.0, 1.0]).torque(Q0, OVERFLOWING)
        np.testing.assert_array_equal(result.command, want[ORDER])
    assert loop_with(arm, "zero_torque").tick(Q0, OVERFLOWING, zero, 0).command == [0.0, 0.0, 0.0]
