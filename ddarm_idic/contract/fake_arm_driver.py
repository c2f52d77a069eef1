"""The fake arm driver's parameters (after the model parameters), all read-only.

:data:`FAKE_ARM_PARAMETERS` (one Spec each). Table: docs/nodes.md (generated).
"""

from __future__ import annotations

from .parameters import Spec, empty_or, finite_list, one_of, unit_quaternion

NODE_NAME = "fake_arm_driver"
CONVENTIONS = ("on_sensor", "on_environment")

S = Spec
FAKE_ARM_PARAMETERS = (
    S("rate", 1000.0, "hardware loop rate (Hz)", read_only=True, range=(1.0, 10000.0)),
    S("integration_rate", 5000.0, "physics steps per second (Hz); 5 kHz keeps the wall contact "
      "accurate (omega dt ~ 0.05) at a few percent of a core", read_only=True,
      range=(100.0, 1.0e6)),
    S("initial_ee_position", [0.2, 0.0], "end-effector start point (the task's position rows, "
      "m); q0 is the manipulability optimum on the self-motion there, searched from the named "
      "arm's seed (the Panda's ready posture) or the planar arm's elbow configuration",
      read_only=True),
    S("initial_ee_orientation", [], "start orientation of the end-effector frame (a unit "
      "quaternion x, y, z, w in the base frame) for a task with orientation rows, as the "
      "simulator's; empty for a position task", empty_or(unit_quaternion), True,
      type="double_array"),
    S("initial_joint_positions", [], "explicit q0 (rad, URDF order)", read_only=True,
      type="double_array"),
    S("hold_until_first_command", True, "the arm is held at its start pose (q fixed, q' = 0, "
      "as by a real arm's brakes or its own position hold) until the first valid command, then "
      "moves under the commands; false: zero torque from the first cycle (a Panda falls under "
      "gravity while the controller starts)", read_only=True),
    S("lock_memory", True, "lock the process's pages into RAM before the loop (mlockall, on "
      "fault), as ros2_control's controller_manager does; a warning when the memory-lock limit "
      "does not allow it", read_only=True),
    S("extra_joints", ["gripper_finger_joint"], "joints published at 0 besides the arm's (a "
      "gripper)", read_only=True, type="string_array"),
    S("wall_enabled", True, "whether the wall exists", read_only=True),
    S("wall_position", 0.65, "wall surface x (m)", read_only=True, range=(-1000.0, 1000.0)),
    S("wall_stiffness", 200000.0, "wall stiffness (N/m)", read_only=True, range=(0.0, 1.0e9)),
    S("wrench_frame", "ee_link", "frame of the wrench", read_only=True),
    S("ft_convention", "on_sensor", "on_sensor (the force on the sensor) | on_environment (the "
      "paper's f)", one_of(CONVENTIONS), True, constraints=" | ".join(CONVENTIONS)),
    S("ft_bias", [0.0] * 6, "constant offset of every wrench (fx fy fz tx ty tz)", finite_list(6),
      True),
    S("duration", 0.0, "wall seconds to run, 0: forever (then a summary line)", read_only=True,
      range=(0.0, 1.0e7)),
)
del S
