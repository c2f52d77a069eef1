"""runtime.reference_source: after a stale period (or a restart) a driving stream starts again
from the arm — its position and velocity (x(q), J q'), no acceleration — and goes on to the
target it had; the reference source does not switch."""

import numpy as np

from ddarm_idic.core.kinematics import end_effector_position, jacobian
from reference_source_cases import DT_NS, Q_PLANAR, make_source, planar

ZERO = np.zeros(3)


def test_a_resumed_stream_starts_from_the_arm_and_goes_on_to_its_target():
    arm = planar()
    source = make_source(arm)
    source.offer_pose("base_link", (0.35, 0.1, 0.0), (0, 0, 0, 1))
    for k in range(40):
        source.sample(k * DT_NS, Q_PLANAR, ZERO)
    assert source.source == "target_pose" and source.stream.mode == "pose"
    # the arm was elsewhere, moving, when the input came back
    q, dq = Q_PLANAR + (0.05, -0.04, 0.02), np.array([0.2, -0.1, 0.3])
    source.resume(after_stale=True)
    ref, secondary, _, switch, _ = source.sample(40 * DT_NS, q, dq)
    assert switch is None and secondary and source.source == "target_pose"
    np.testing.assert_allclose(ref.x, end_effector_position(arm, q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ref.dx, jacobian(arm, q) @ dq, rtol=0, atol=1e-12)
    assert not ref.ddx.any()
    for k in range(41, 600):
        ref, *_ = source.sample(k * DT_NS, q, dq)
    np.testing.assert_array_equal(ref.x, [0.35, 0.1])
    assert source.stream.mode == "held"
