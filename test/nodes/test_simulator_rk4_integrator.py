"""integrator: rk4 in the node: the simulator integrates with the classical Runge-Kutta scheme
(its accuracy against the exact solution: test_core_integrator_agreement.py); every tick under
a torque, in contact with a wall, is the ROS-free rk4 simulator's, and not the default
semi-implicit Euler's."""

import numpy as np
from simulator_driver_harness import LockstepDriver, run_ticks

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

WALL = 0.19  # m: just inside the start point x0 = (0.2, 0), so the wall force acts too
TORQUES = ([20.0, -10.0, 4.0], [-5.0, 8.0, -3.0], [0.0, 0.0, 0.0])


def test_node_integrates_with_rk4(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "integrator:=rk4", "-p", f"wall_position:={WALL}")
    with LockstepDriver(ros_env, log=lambda: nodes.log_text(sim)) as driver:
        state, _ = driver.wait_for_first_tick()
        assert "Hz integration (rk4)" in nodes.log_text(sim)
        q0 = np.array(state.position)
        ticks = [driver.tick(tau)[0] for tau in TORQUES]
    arm = load_arm_model()
    rk4 = ArmSimulator(arm, Wall(position=WALL), q0, dt=4e-5, integrator="rk4")
    euler = ArmSimulator(arm, Wall(position=WALL), q0, dt=4e-5, integrator="semi_implicit_euler")
    for state, tau in zip(ticks, TORQUES):
        q, dq = run_ticks(rk4, tau)
        q_euler, _ = run_ticks(euler, tau)
        np.testing.assert_allclose(state.position, q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(state.velocity, dq, rtol=0, atol=1e-12)
        assert np.abs(q_euler - q).max() > 1e-9  # the schemes are told apart
    assert sim.poll() is None
