"""A force reference of zero changes nothing: for every law, task, basis and objective, ticks with
``TaskReference.force`` = 0 (an array or a list) are bit-identical to ticks without a force
reference (force None, what every caller did before f_d existed), along a sequence of states
(the null basis transported from tick to tick)."""

import numpy as np
import pytest

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.core.laws import LAW_BY_NAME, LAWS, ImpedanceGains, TaskReference
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.robots import PANDA_READY
from ddarm_idic.core.scenario import panda_gains
from panda_cases import panda

FIELDS = ("tau", "tau_unclipped", "x", "dx", "e", "de", "dx_N", "dx_Nd")


def cases():
    """Every combination a controller accepts (projected_osc and no_null_control: position
    rows and the manipulability objective)."""
    for arm_name in ("planar", "pose", "position"):
        for law in LAWS:
            for basis in ("euclidean", "weighted"):
                for objective in OBJECTIVES:
                    if LAW_BY_NAME[law].fits(arm_name == "pose", objective):
                        yield arm_name, law, basis, objective


def arm_and_start(arm_name):
    if arm_name == "planar":
        return load_arm_model(), ImpedanceGains(), np.array([0.3, 1.2, 0.9])
    arm = panda(arm_name)
    return arm, panda_gains(arm.task_axes), np.array(PANDA_READY)


def states(arm, q0, rng):
    p, R = end_effector_pose(arm, q0)
    for _ in range(4):
        q = q0 + 0.1 * rng.normal(size=arm.n)
        dq = 0.5 * rng.normal(size=arm.n)
        x_d = p[arm.position_axes] + 0.01 * rng.normal(size=len(arm.position_axes))
        reference = (x_d, 0.1 * rng.normal(size=arm.m), rng.normal(size=arm.m),
                     R if arm.has_orientation else None)
        yield q, dq, 5.0 * rng.normal(size=arm.m), reference


@pytest.mark.parametrize("arm_name, law, basis, objective", list(cases()))
def test_zero_force_reference_is_bit_identical(arm_name, law, basis, objective):
    arm, gains, q0 = arm_and_start(arm_name)
    without = IdicController(arm, gains, law=law, basis=basis, objective=objective)
    zeros = IdicController(arm, gains, law=law, basis=basis, objective=objective)
    listed = IdicController(arm, gains, law=law, basis=basis, objective=objective)
    for q, dq, f, (x_d, dx_d, ddx_d, R_d) in states(arm, q0, np.random.default_rng(7)):
        for secondary in (True, False):
            a = without.compute(q, dq, f, TaskReference(x_d, dx_d, ddx_d, R_d), secondary)
            b = zeros.compute(
                q, dq, f, TaskReference(x_d, dx_d, ddx_d, R_d, force=np.zeros(arm.m)), secondary)
            c = listed.compute(
                q, dq, f, TaskReference(x_d, dx_d, ddx_d, R_d, force=[0] * arm.m), secondary)
            for name in FIELDS:
                assert np.array_equal(getattr(a, name), getattr(b, name)), name
                assert np.array_equal(getattr(a, name), getattr(c, name)), name
            assert a.manipulability == b.manipulability == c.manipulability
            assert np.any(a.tau != 0.0)  # the comparison is not between zeros
