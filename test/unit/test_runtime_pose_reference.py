"""SampledRotation interpolates R_d, omega_d, omega_d' between reference points: exact at the
points, and between them close to a rotation path whose rates come from finite differences of
its closed form (an independent derivation); TaskTargets holds, joins and passes a pose
reference through without a jump (runtime, ROS-free)."""

import numpy as np
import pinocchio as pin

from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.robots import PANDA_READY, load_named_arm
from ddarm_idic.runtime.pose_reference import PoseReference, SampledRotation
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner
from ddarm_idic.runtime.task_targets import TaskTargets, joiner_dimension

A = np.array([0.7, -0.2, 0.4])
B = np.array([-0.3, 0.9, 0.5])
R0 = np.asarray(pin.exp3(np.array([0.4, 0.1, -1.2])))


def rotation(t):
    """A path whose rotation axis turns (exp of non-parallel vectors): omega is not constant."""
    return np.asarray(pin.exp3(t * t * A)) @ np.asarray(pin.exp3(t * B)) @ R0


def omega(t, h=1e-5):
    """Base-frame angular velocity: vee(R' R^T) from a central difference of the closed form."""
    return np.asarray(pin.log3(rotation(t + h) @ rotation(t - h).T)) / (2 * h)


def alpha(t, h=1e-4):
    return (omega(t + h) - omega(t - h)) / (2 * h)


def test_exact_at_points_and_close_between():
    times = np.arange(0, 251) * 0.004  # 250 Hz over 1 s
    ref = SampledRotation(times, [rotation(t) for t in times], [omega(t) for t in times],
                          [alpha(t) for t in times])
    for t in times[[0, 1, 100, 249]]:
        R, w, dw = ref.sample(float(t))
        assert np.abs(R - rotation(t)).max() < 1e-12
        assert np.abs(w - omega(t)).max() < 1e-9
        assert np.abs(dw - alpha(t)).max() < 1e-6
    for t in times[:-1] + 0.0017:  # between the points
        R, w, dw = ref.sample(float(t))
        assert np.linalg.norm(pin.log3(R @ rotation(t).T)) < 1e-9
        assert np.abs(w - omega(t)).max() < 1e-6
        assert np.abs(dw - alpha(t)).max() < 1e-3
    # outside: held at rest
    R, w, dw = ref.sample(-0.5)
    assert np.allclose(R, rotation(0.0)) and not w.any() and not dw.any()
    R, w, dw = ref.sample(2.0)
    assert np.allclose(R, rotation(1.0)) and not w.any() and not dw.any()


def test_pose_target_holds_joins_and_passes_the_reference_through():
    arm = load_named_arm("panda", "pose")
    q, dq = np.array(PANDA_READY), np.zeros(7)
    p, R = end_effector_pose(arm, q)
    joiner = ReferenceJoiner(joiner_dimension(arm))
    targets = TaskTargets(arm, joiner)
    hold, secondary, event = targets.sample(0, q, dq)
    assert event.kind == "hold" and not secondary
    assert np.abs(hold.rotation - R).max() == 0.0 and np.abs(hold.x - p).max() == 0.0

    # a reference 5 mm and 0.2 rad away from the arm, turning about a fixed tilted axis
    times = np.linspace(0.0, 2.0, 501)
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    rotations = [np.asarray(pin.exp3((0.2 + 0.1 * t) * axis)) @ R for t in times]
    positions = [p + (0.005 + 0.01 * t, 0.0, 0.0) for t in times]
    reference = PoseReference(
        SampledReference(times, positions, np.tile((0.01, 0.0, 0.0), (501, 1)), np.zeros((501, 3))),
        SampledRotation(times, rotations, np.tile(0.1 * axis, (501, 1)), np.zeros((501, 3))), 6)
    targets.set_reference(reference, 0)
    first, secondary, event = targets.sample(4_000_000, q, dq)
    assert secondary and event.kind == "reference" and event.plan is not None
    # the join starts at the arm's pose and rest
    assert np.linalg.norm(pin.log3(first.rotation @ R.T)) < 1e-12 and np.abs(first.x - p).max() < 1e-12
    assert np.abs(first.dx).max() < 1e-12
    previous = first
    for k in range(2, 400):
        t = k * 4_000_000
        target, _, _ = targets.sample(t, q, dq)
        # no jump: at most the 0.1 rad/s + join speed per 4 ms tick
        assert np.linalg.norm(pin.log3(target.rotation @ previous.rotation.T)) < 5e-3
        previous = target
        if joiner.join is None:
            break
    else:
        raise AssertionError("the join did not end")
    p_d, v_d, a_d, R_d, w_d, dw_d = reference.sample_pose(t * 1e-9)
    assert np.abs(target.rotation - R_d).max() == 0.0  # passed through
    assert np.allclose(target.dx, np.concatenate((v_d, w_d))) and np.allclose(target.x, p_d)
