"""runtime.sim_setup: the simulator's contact and start pose from its parameter values: no wall,
the paper's wall or a contact plane (normalised); q0 given, or the manipulability optimum at the
start point (on the start point, checked by forward kinematics); the reasons a start pose is
refused (orientation rows without orientation, no default seed, an unreachable point)."""

import numpy as np
import pytest

from ddarm_idic.contract.catalogue import node_parameters
from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.runtime.sim_setup import StartPoseError, contact_from, start_configuration


def defaults(**changes):
    values = {spec.name: spec.default for spec in node_parameters("simulator")}
    values.update(changes)
    return values


def test_contact_from_the_wall_parameters():
    wall = contact_from(defaults())
    assert isinstance(wall, Wall) and (wall.position, wall.stiffness) == (0.65, 200000.0)
    assert contact_from(defaults(wall_enabled=False)) is None
    plane = contact_from(defaults(wall_point=[0.0, 0.0, 0.3], wall_normal=[0.0, 0.0, -2.0]))
    assert isinstance(plane, ContactPlane) and np.allclose(plane.normal, (0.0, 0.0, -1.0))


def test_start_configuration():
    arm = load_arm_model()
    q0 = start_configuration(arm, defaults())
    assert np.abs(end_effector_position(arm, q0) - (0.2, 0.0)).max() < 1e-6
    given = start_configuration(arm, defaults(initial_joint_positions=[0.1, 0.2, 0.3]))
    assert given.tolist() == [0.1, 0.2, 0.3]
    with pytest.raises(StartPoseError, match="initial_ee_position"):
        start_configuration(arm, defaults(initial_ee_position=[2.0, 0.0]))  # out of reach


def test_refused_start_poses():
    panda = load_named_arm("panda", "pose")
    with pytest.raises(StartPoseError, match="orientation rows"):
        start_configuration(panda, defaults(initial_ee_position=[0.45, 0.0, 0.6]))
    four = load_named_arm("panda", "position")  # 7 joints, no named arm given: no seed
    with pytest.raises(StartPoseError, match="no default seed for a 7-joint arm"):
        start_configuration(four, defaults(initial_ee_position=[0.45, 0.0, 0.6]))
