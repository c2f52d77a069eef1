"""Secondary objectives: each gradient is the finite-difference gradient of its value, each rate
g' = (d grad p / dq) q' the finite difference of the gradient along q' (Panda, joint limits
of the URDF), and joint_limits stays finite at and beyond a limit."""

import numpy as np
import pytest

from ddarm_idic.core.objectives import (
    LIMIT_MARGIN,
    OBJECTIVES,
    joint_objective_terms,
    objective_code,
    objective_gradient,
    objective_value,
)
from panda_cases import panda, random_states


@pytest.mark.parametrize("objective", OBJECTIVES)
@pytest.mark.parametrize("task", ("pose", "position"))
def test_gradient_is_the_derivative_of_the_value(objective, task):
    arm = panda(task)
    for q, dq in random_states(arm, 5, seed=8):
        g = objective_gradient(objective, arm, q)
        s = 1e-6
        fd = np.array([
            (objective_value(objective, arm, q + s * e) - objective_value(objective, arm, q - s * e)) / (2 * s)
            for e in np.eye(arm.n)
        ])
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-8 * max(1.0, np.abs(fd).max()))
        assert np.abs(g).max() > 0.0


@pytest.mark.parametrize("objective", ("joint_centre", "joint_limits"))
def test_rate_is_the_directional_derivative_of_the_gradient(objective):
    arm = panda("pose")
    code = objective_code(objective)
    lower, upper = arm.lower_limits, arm.upper_limits
    for q, dq in random_states(arm, 5, seed=9):
        _, g, dg = joint_objective_terms(code, q, dq, lower, upper)
        s = 1e-6
        ahead = joint_objective_terms(code, q + s * dq, dq, lower, upper)[1]
        behind = joint_objective_terms(code, q - s * dq, dq, lower, upper)[1]
        np.testing.assert_allclose(dg, (ahead - behind) / (2 * s), rtol=1e-5, atol=1e-9)


def test_joint_centre_is_zero_at_the_centre_and_joint_limits_finite_at_a_limit():
    arm = panda("pose")
    lower, upper = arm.lower_limits, arm.upper_limits
    centre = 0.5 * (lower + upper)
    value, g, _ = joint_objective_terms(objective_code("joint_centre"), centre, np.zeros(arm.n), lower, upper)
    assert value == 0.0 and not g.any()
    value, g, _ = joint_objective_terms(objective_code("joint_limits"), centre, np.zeros(arm.n), lower, upper)
    assert value == pytest.approx(-arm.n) and np.abs(g).max() < 1e-12
    beyond = upper + 0.5
    value, g, dg = joint_objective_terms(objective_code("joint_limits"), beyond, np.ones(arm.n), lower, upper)
    assert np.all(np.isfinite(g)) and np.all(g < 0.0)  # pushes back inside, finite
    assert not dg.any()  # clamped: no rate
    margin_gradient = joint_objective_terms(
        objective_code("joint_limits"), upper - LIMIT_MARGIN * (upper - lower), np.zeros(arm.n), lower, upper
    )[1]
    np.testing.assert_allclose(g, margin_gradient)


def test_joints_without_limits_take_no_part():
    q = np.array([0.3, 5.0])
    lower = np.array([-1.0, -np.finfo(float).max])
    upper = np.array([1.0, np.finfo(float).max])
    for code in (1, 2):
        _, g, dg = joint_objective_terms(code, q, np.ones(2), lower, upper)
        assert g[1] == 0.0 and dg[1] == 0.0 and g[0] != 0.0


def test_unknown_objective_is_rejected():
    with pytest.raises(ValueError, match="objective must be one of"):
        objective_code("comfort")
