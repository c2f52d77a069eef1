"""The parameters that let the nodes drive another arm: ``arm``, ``task``, ``locked_joints``
(shared model parameters), the controller's ``objective`` and ``null_basis``, the simulator's
contact plane and initial orientation, a pose reference's rotation.  Good values give the arm
they name; bad or contradicting ones are rejected with the reason (in-process nodes)."""

import numpy as np
import pytest
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from geometry_msgs.msg import Transform, Twist

from ddarm_idic.core.reference import ReferenceError
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.conversions import reference_from_message
from ddarm_idic.nodes.simulator import SimulatorNode
from ddarm_idic.contract.controller import controller_parameters

PANDA_JOINTS = "joints:=[" + ", ".join(f"panda_joint{i}" for i in range(1, 8)) + "]"
PANDA = ["-p", "arm:=panda", "-p", "ee_frame:=panda_hand_tcp", "-p", PANDA_JOINTS]


def model(context, *cli):
    node = Node("model_params", context=context, cli_args=["--ros-args", *cli])
    try:
        P.declare_model_parameters(node)
        return P.load_model(node)
    finally:
        node.destroy_node()


def test_named_arm_and_tasks(context):
    arm = model(context, *PANDA, "-p", "task:=pose")
    assert (arm.n, arm.m, arm.r) == (7, 6, 1) and arm.base_frame == "panda_link0"
    assert "panda_finger_joint1" not in arm.joint_names  # locked by the named arm
    arm = model(context, *PANDA, "-p", "task:=position")
    assert (arm.m, arm.r) == (3, 4) and not arm.has_orientation
    arm = model(context, *PANDA, "-p", "task:=pose", "-p", 'task_axes:=["x", "y", "z", "rx", "ry", "rz"]')
    assert arm.m == 6  # a task_axes override that restates the task is fine
    arm = model(context)  # the defaults: the paper's planar arm, task axes x, y
    assert (arm.n, arm.m) == (3, 2)


@pytest.mark.parametrize("cli, reason", [
    (["-p", "arm:=kuka"], "arm: must be one of"),
    (["-p", "arm:=panda", "-p", "urdf_path:=/tmp/arm.urdf"], "both give the URDF"),
    (["-p", "task:=twist"], "task: must be one of"),
    (["-p", "task:=pose", "-p", 'task_axes:=["x", "y"]'], "contradicts task_axes"),
    (PANDA + ["-p", "task:=pose", "-p", "locked_joints:=[panda_finger_joint1]"], "missing"),
])
def test_bad_model_parameters(context, cli, reason):
    with pytest.raises(P.StartupError, match=reason):
        model(context, *cli)


def test_controller_objective_and_null_basis_checks():
    arm = load_named_arm("panda", "pose")
    names = [f"panda_joint{i}" for i in range(1, 8)]
    specs = {s.name: s for s in controller_parameters(arm, names, arm.effort_limits.tolist(), lambda v: None)}
    assert specs["objective"].read_only and specs["null_basis"].read_only
    for name, good in (("objective", ("manipulability", "joint_centre", "joint_limits")),
                       ("null_basis", ("euclidean", "weighted"))):
        assert all(specs[name].check(value) is None for value in good)
        assert "must be one of" in specs[name].check("bogus")
    # the gains of a 6-D task: 6 or 36 values
    assert specs["Kd"].check([900.0, 900.0, 900.0, 30.0, 30.0, 10.0]) is None
    assert "36 values" in specs["Kd"].check([900.0, 0.0, 0.0, 900.0])


def simulator(context, *cli):
    return SimulatorNode(context=context, cli_args=["--ros-args", *PANDA, "-p", "task:=pose",
                                                    "-p", "wrench_frame:=panda_hand_tcp", *cli])


def test_simulator_contact_plane_and_initial_orientation(context):
    down = ["-p", "initial_ee_position:=[0.45, 0.0, 0.6]", "-p", "initial_ee_orientation:=[1.0, 0.0, 0.0, 0.0]"]
    node = simulator(context, *down, "-p", "wall_point:=[0.45, 0.0, 0.33]", "-p", "wall_normal:=[0.0, 0.0, -2.0]")
    try:
        assert np.allclose(node.wall.normal, (0.0, 0.0, -1.0)) and node.wall.point == (0.45, 0.0, 0.33)
        p = node.sim.p
        assert np.abs(p - (0.45, 0.0, 0.6)).max() < 1e-9
        from ddarm_idic.core.kinematics import end_effector_pose
        _, R = end_effector_pose(node.arm, node.sim.q)
        assert np.abs(R - np.diag([1.0, -1.0, -1.0])).max() < 1e-9
        assert node.arm.model.gravity.linear[2] == -9.81  # the vertical arm feels gravity
    finally:
        node.destroy_node()
    for cli, reason in (
        (down + ["-p", "wall_point:=[0.45, 0.0, 0.33]"], "go together"),
        (down + ["-p", "wall_point:=[0.0, 0.0, 0.0]", "-p", "wall_normal:=[0.0, 0.0, 0.0]"], "zero vector"),
        (["-p", "initial_ee_position:=[0.45, 0.0, 0.6]", "-p", "initial_ee_orientation:=[1.0, 1.0, 0.0, 0.0]"],
         "unit quaternion"),
        (["-p", "initial_ee_position:=[0.45, 0.0, 0.6]"], "orientation rows"),
        (["-p", "initial_ee_position:=[0.45, 0.0]", "-p", "initial_ee_orientation:=[1.0, 0.0, 0.0, 0.0]"],
         "must have 3 elements"),
    ):
        with pytest.raises(P.StartupError, match=reason):
            simulator(context, *cli).destroy_node()


def test_pose_reference_needs_unit_quaternions():
    arm = load_named_arm("panda", "pose")
    msg = MultiDOFJointTrajectory()
    point = MultiDOFJointTrajectoryPoint(transforms=[Transform()], velocities=[Twist()], accelerations=[Twist()])
    msg.points = [point]
    point.transforms[0].rotation.w = 0.0  # (0, 0, 0, 0): no rotation
    with pytest.raises(ReferenceError, match="not a unit quaternion"):
        reference_from_message(msg, arm, "panda_link0")
    point.transforms[0].rotation.x = 1.0  # pi about x
    point.transforms[0].translation.z = 0.6
    _, reference = reference_from_message(msg, arm, "panda_link0")
    p, v, a, R, w, dw = reference.sample_pose(0.0)
    assert p.tolist() == [0.0, 0.0, 0.6] and np.allclose(R, np.diag([1.0, -1.0, -1.0]))
    # the planar arm reads the same message without its rotation
    _, planar = reference_from_message(msg, load_named_arm("ddarm2"), "panda_link0")
    assert planar.m == 2
