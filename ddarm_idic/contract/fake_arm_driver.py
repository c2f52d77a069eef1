"""The fake arm driver's parameters (after the model parameters), all read-only.

:data:`FAKE_ARM_PARAMETERS` (one Spec each). Table: docs/nodes.md (generated).
"""

from __future__ import annotations

from .parameters import Spec, finite_list, one_of

NODE_NAME = "fake_arm_driver"
CONVENTIONS = ("on_sensor", "on_environment")

S = Spec
FAKE_ARM_PARAMETERS = (
    S("rate", 1000.0, "hardware loop rate (Hz)", read_only=True, range=(1.0, 10000.0)),
    S("integration_rate", 5000.0, "physics steps per second (Hz); 5 kHz keeps the wall contact "
      "accurate (omega dt ~ 0.05) at a few percent of a core", read_only=True,
      range=(100.0, 1.0e6)),
    S("initial_ee_position", [0.2, 0.0], "end-effector start point (m)", read_only=True),
    S("initial_joint_positions", [], "explicit q0 (rad, URDF order)", read_only=True,
      type="double_array"),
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
