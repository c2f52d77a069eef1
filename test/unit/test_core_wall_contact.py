"""The wall of section 5: f = K_e * penetration along +x is the force ON the environment (eq. 3).

* zero when the end-effector is in front of the wall (x <= 0.65 m), K_e dx behind it;
* sign: f points into the wall (+x), and the simulator applies -f to the arm:
  an arm pressed into the wall with zero torque is accelerated back (x'' < 0),
  with x'' = -Lambda^-1 f exactly (the arm at rest, no gravity in the plane).
"""

import numpy as np
import pytest

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.kinematics import end_effector_position, jacobian
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

ARM = load_arm_model()
WALL = Wall()


@pytest.mark.parametrize("x", [0.0, 0.3, 0.6499999, 0.65, -1.0])
def test_no_force_in_free_space(x):
    np.testing.assert_array_equal(WALL.force(np.array([x, 0.1])), [0.0, 0.0])


@pytest.mark.parametrize("depth", [1e-6, 1e-4, 2.5e-3])
def test_linear_spring_along_the_wall_normal(depth):
    f = WALL.force(np.array([0.65 + depth, -0.3]))
    np.testing.assert_allclose(f, [200_000.0 * depth, 0.0], rtol=1e-6)
    assert f[0] > 0.0  # pushes the environment away from the arm, into the wall


def test_simulator_pushes_the_arm_back_out_of_the_wall():
    # a configuration with the end-effector 1 mm behind the wall at x = 0.65
    q = np.array([-0.3, 0.5, 0.4])
    for _ in range(50):
        x = end_effector_position(ARM, q)
        q = q + np.linalg.pinv(jacobian(ARM, q)) @ (np.array([0.651, 0.05]) - x)
    sim = ArmSimulator(ARM, WALL, q, integrator="rk4")
    np.testing.assert_allclose(sim.force, [200.0, 0.0], rtol=1e-9)
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    sim.set_torque(np.zeros(3))
    sim.step()
    # one 40 us step from rest: x' ~ dt x'', with x'' = -Lambda^-1 f
    ddx = jacobian(ARM, sim.q) @ sim.dq / sim.dt
    np.testing.assert_allclose(ddx, -np.linalg.solve(Lambda, [200.0, 0.0]), rtol=1e-3)
    assert ddx[0] < 0.0
