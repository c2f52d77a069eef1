"""runtime.force_reference: f_d from a wrench reference in the base frame (as is) or the
end-effector frame (rotated into the base frame at each q: on the planar arm R = Rz(q1+q2+q3),
all its joints turning about z); a bad one (unknown frame, non-finite, beyond the bound) is
rejected with a reason and the previous f_d stays; an all-zero wrench clears it."""

import numpy as np

from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.runtime.force_reference import ForceReference
from reference_source_cases import Q_PANDA, Q_PLANAR, panda, planar


def test_planar_base_and_end_effector_frames():
    arm = planar()
    f_d = ForceReference(arm, "base_link")
    assert f_d.at(Q_PLANAR) is None and not f_d.active
    assert f_d.offer("base_link", (20.0, -5.0, 3.0), (0.0, 0.0, 1.0)) is None
    np.testing.assert_array_equal(f_d.at(Q_PLANAR), [20.0, -5.0])  # the task rows x, y
    assert f_d.offer("ee_link", (10.0, 2.0, 0.0), (0.0, 0.0, 0.0)) is None
    for q in (Q_PLANAR, Q_PLANAR + (0.3, -0.2, 0.6)):
        phi = q.sum()
        c, s = np.cos(phi), np.sin(phi)
        np.testing.assert_allclose(f_d.at(q), [10 * c - 2 * s, 10 * s + 2 * c], rtol=0, atol=1e-12)
    assert f_d.offer("base_link", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)) is None
    assert f_d.at(Q_PLANAR) is None and not f_d.active  # all zero: no force reference


def test_panda_end_effector_wrench_turns_with_the_hand():
    arm = panda()
    f_d = ForceReference(arm, "panda_link0")
    force, torque = np.array([0.0, 2.0, 15.0]), np.array([0.1, -0.2, 0.3])
    assert f_d.offer("panda_hand_tcp", force, torque) is None
    for q in (Q_PANDA, Q_PANDA + 0.2):
        R = end_effector_pose(arm, q)[1]
        np.testing.assert_allclose(f_d.at(q), np.concatenate((R @ force, R @ torque)),
                                   rtol=0, atol=1e-12)


def test_bad_wrench_references_are_rejected_and_the_previous_kept():
    arm = planar()
    f_d = ForceReference(arm, "base_link")
    assert f_d.offer("base_link", (20.0, 0.0, 0.0), (0.0, 0.0, 0.0)) is None
    bad = {
        ("world", (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)): "neither the base frame",
        ("", (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)): "neither the base frame",
        ("base_link", (np.nan, 0.0, 0.0), (0.0, 0.0, 0.0)): "force.x is not finite",
        ("ee_link", (1.0, 0.0, 0.0), (0.0, np.inf, 0.0)): "torque.y is not finite",
        ("base_link", (1e7, 0.0, 0.0), (0.0, 0.0, 0.0)): "beyond",
    }
    for (frame, force, torque), why in bad.items():
        reason = f_d.offer(frame, force, torque)
        assert reason and why in reason, (frame, force, torque, reason)
        np.testing.assert_array_equal(f_d.at(Q_PLANAR), [20.0, 0.0])
    assert "base_link" in f_d.describe() and "20.0" in f_d.describe()
