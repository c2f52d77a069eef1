"""contract.controller: gain_ramp_time takes [0, 60] s and nothing else (a reason otherwise);
impedance_frame takes base | end_effector, and end_effector only for task rows the hand's rotation
maps onto themselves (x, y of the planar arm; position and pose of the Panda, not x alone or
x, z), with a reason naming the rows."""

import math

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.contract.controller import controller_parameters


def checks(arm):
    joints = [f"j{i}" for i in range(arm.n)]
    specs = controller_parameters(arm, joints, arm.effort_limits.tolist(), lambda v: None)
    return {s.name: s for s in specs}


def test_gain_ramp_time_range():
    spec = checks(load_arm_model())["gain_ramp_time"]
    assert spec.default == 0.5 and not spec.read_only and spec.range == (0.0, 60.0)
    for value in (0.0, 0.004, 0.5, 60.0):
        assert spec.check(value) is None, value
    for value in (-0.001, 60.001, math.nan, math.inf, -math.inf, "0.5", True, None):
        why = spec.check(value)
        assert why and ("[0.0, 60.0]" in why or "finite number" in why), (value, why)


def test_impedance_frame_values_and_tasks():
    planar = checks(load_arm_model())["impedance_frame"]
    assert planar.default == "base" and planar.read_only
    assert planar.check("base") is None and planar.check("end_effector") is None
    for value in ("tool", "", "End_Effector"):
        assert "must be one of ['base', 'end_effector']" in planar.check(value), value
    for task in ("pose", "position"):
        check = checks(load_named_arm("panda", task))["impedance_frame"].check
        assert check("end_effector") is None
    for arm, rows in ((load_arm_model(None, "ee_link", ["x"]), "[0]"),
                      (load_named_arm("panda", ["x", "z"]), "[0, 2]"),
                      (load_named_arm("panda", ["x", "y", "z", "rz"]), "[0, 1, 2, 5]")):
        check = checks(arm)["impedance_frame"].check
        assert check("base") is None
        why = check("end_effector")
        assert why and f"task rows {rows} are not closed" in why, why
