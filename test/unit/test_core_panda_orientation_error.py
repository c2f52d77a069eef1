"""The orientation error of the pose task: e_o = log(R_d R^T) (base frame) and its rate.

* the compiled log map equals Pinocchio's log3, also within 1e-9 rad of 0 and of pi;
* d/dt e_o = Jlog(E) (E^T omega_d - omega) (E = R_d R^T) against central differences along
  rotations R(t) = exp(t [w]) R_0 and R_d(t) = exp(t [w_d]) R_d0, and along the Panda's
  motion (omega = J_w q' from the frame Jacobian); at E = I it is omega_d - omega;
* task_error puts x_d - p on the position rows and log(R_d R^T) on the orientation rows.
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.kinematics import end_effector_pose, jacobian
from ddarm_idic.core.small_linalg import IMPLEMENTATIONS
from ddarm_idic.core.task import orientation_error, orientation_error_rate, task_error, task_rows
from panda_cases import panda, random_states

RNG = np.random.default_rng(5)


def random_rotation(rng, angle=None):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return pin.exp3(axis * (rng.uniform(0, np.pi) if angle is None else angle))


@pytest.mark.parametrize("angle", [None, 0.0, 1e-12, 1e-6, 0.3, 2.0, np.pi - 0.31, np.pi - 0.29,
                                   np.pi - 1e-4, np.pi - 1e-9, np.pi])
def test_log_map_matches_pinocchio(angle):
    for version in ("loops", "numpy"):
        log = IMPLEMENTATIONS["rotation_log"][version]
        for _ in range(20):
            R = random_rotation(RNG, angle)
            expected = pin.log3(R)
            got = log(np.ascontiguousarray(R))
            if angle is not None and angle > np.pi - 1e-6:  # axis sign is ambiguous at pi
                np.testing.assert_allclose(pin.exp3(got), R, atol=1e-7)
                assert np.linalg.norm(got) == pytest.approx(np.linalg.norm(expected), abs=1e-7)
            else:
                np.testing.assert_allclose(got, expected, atol=1e-12)


def test_error_rate_matches_finite_differences_of_rotations():
    for _ in range(20):
        R0, Rd0 = random_rotation(RNG), random_rotation(RNG)
        if np.linalg.norm(pin.log3(Rd0 @ R0.T)) > np.pi - 0.2:
            continue
        w, w_d = RNG.normal(size=3), RNG.normal(size=3)
        s = 1e-6
        e = lambda t: orientation_error(pin.exp3(t * w_d) @ Rd0, pin.exp3(t * w) @ R0)  # noqa: E731
        rate_fd = (e(s) - e(-s)) / (2 * s)
        np.testing.assert_allclose(orientation_error_rate(Rd0, R0, w_d, w), rate_fd, atol=1e-7)
    R = random_rotation(RNG)
    w, w_d = RNG.normal(size=3), RNG.normal(size=3)
    np.testing.assert_allclose(orientation_error_rate(R, R, w_d, w), w_d - w, atol=1e-14)


def test_error_rate_along_the_panda_motion():
    arm = panda("pose")
    R_d = np.diag([1.0, -1.0, -1.0])
    for q, dq in random_states(arm, 8, seed=3):
        omega = jacobian(arm, q)[3:] @ dq
        s = 1e-6
        rate_fd = (orientation_error(R_d, end_effector_pose(arm, q + s * dq)[1])
                   - orientation_error(R_d, end_effector_pose(arm, q - s * dq)[1])) / (2 * s)
        _, R = end_effector_pose(arm, q)
        if np.linalg.norm(orientation_error(R_d, R)) > np.pi - 0.2:
            continue
        np.testing.assert_allclose(orientation_error_rate(R_d, R, np.zeros(3), omega), rate_fd, atol=1e-6)


def test_task_error_rows():
    axes = np.ascontiguousarray(task_rows("pose"), dtype=np.int64)
    p, p_d = RNG.normal(size=3), RNG.normal(size=3)
    R, R_d = random_rotation(RNG, 0.4), random_rotation(RNG, 0.7)
    e = task_error(axes, p, np.ascontiguousarray(R), p_d, np.ascontiguousarray(R_d))
    np.testing.assert_allclose(e[:3], p_d - p, atol=1e-15)
    np.testing.assert_allclose(e[3:], pin.log3(R_d @ R.T), atol=1e-12)
    # a subset: x, z and the rotation about z
    axes = np.ascontiguousarray(task_rows(("x", "z", "rz")), dtype=np.int64)
    e = task_error(axes, p, np.ascontiguousarray(R), p_d[[0, 2]], np.ascontiguousarray(R_d))
    np.testing.assert_allclose(e, [p_d[0] - p[0], p_d[2] - p[2], pin.log3(R_d @ R.T)[2]], atol=1e-12)
    # exp(e_o) R = R_d: the error is the rotation that takes R to R_d, in base axes
    np.testing.assert_allclose(pin.exp3(pin.log3(R_d @ R.T)) @ R, R_d, atol=1e-12)


def test_task_rows_names_and_errors():
    assert task_rows("position").tolist() == [0, 1, 2]
    assert task_rows(("rz", "x")).tolist() == [0, 5]  # position rows first
    for bad in (("x", "x"), (), ("w",), "spin"):
        with pytest.raises(ValueError):
            task_rows(bad)
