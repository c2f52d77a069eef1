"""The Panda comes from the installed example-robot-data (no network): 7 joints (fingers locked),
TCP frame, base frame panda_link0, gravity on, the URDF's effort and position limits; tasks
pose (m = 6, r = 1) and position (m = 3, r = 4); readable errors for what cannot be built."""

import numpy as np
import pytest

from ddarm_idic.core import robots
from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.core.model import ModelError, load_arm_model
from ddarm_idic.core.robots import PANDA_READY, load_named_arm, panda_urdf_path


def test_urdf_is_installed_with_the_package():
    path = panda_urdf_path()
    assert path.is_file() and path.name == "panda.urdf"
    assert "example-robot-data" in str(path)


@pytest.mark.parametrize("task, m", [("pose", 6), ("position", 3)])
def test_panda_model(task, m):
    arm = load_named_arm("panda", task)
    assert (arm.n, arm.m, arm.r) == (7, m, 7 - m)
    assert arm.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert arm.ee_frame == "panda_hand_tcp" and arm.base_frame == "panda_link0"
    np.testing.assert_array_equal(arm.effort_limits, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_allclose(arm.model.gravity.linear, [0.0, 0.0, -9.81])
    assert arm.lower_limits[3] == pytest.approx(-3.0718) and arm.upper_limits[5] == pytest.approx(3.7525)
    assert arm.has_orientation == (task == "pose")
    # the ready posture: TCP 0.307 m in front, 0.487 m up, pointing down
    p, R = end_effector_pose(arm, np.array(PANDA_READY))
    np.testing.assert_allclose(p, [0.3069, 0.0, 0.4869], atol=1e-3)
    np.testing.assert_allclose(R, np.diag([1.0, -1.0, -1.0]), atol=1e-5)
    # the locked fingers' mass stays on the hand: total mass of the URDF
    assert sum(inertia.mass for inertia in arm.model.inertias) == pytest.approx(17.4519, abs=1e-3)


def test_locked_joints_and_errors():
    with pytest.raises(ModelError, match="joint 'no_such_joint' to lock"):
        load_arm_model(panda_urdf_path(), ee_frame="panda_hand_tcp", task_axes="pose",
                       locked_joints=("no_such_joint",))
    with pytest.raises(ModelError, match="not one of"):
        load_named_arm("panda", task=("x", "w"))
    with pytest.raises(ModelError, match="arm 'ur5'"):
        load_named_arm("ur5")
    # without locking, the fingers are joints of the model
    full = load_arm_model(panda_urdf_path(), ee_frame="panda_hand_tcp", task_axes="pose")
    assert full.n == 9


def test_missing_robot_data_gives_a_readable_error(monkeypatch, tmp_path):
    monkeypatch.setenv(robots.MODEL_DIR_ENV, str(tmp_path))
    monkeypatch.setattr(robots.sys, "path", [str(tmp_path)])
    with pytest.raises(ModelError, match="pip install example-robot-data"):
        robots.panda_urdf_path()


def test_model_dir_variable_is_honoured(monkeypatch, tmp_path):
    real = robots.example_robot_data_dir()
    monkeypatch.setenv(robots.MODEL_DIR_ENV, str(real))
    monkeypatch.setattr(robots.sys, "path", [str(tmp_path)])
    assert robots.panda_urdf_path() == real / robots.PANDA_URDF
