"""initial_joint_positions: the simulator starts at rest at exactly that q0 (model joint order)
instead of the manipulability optimum at initial_ee_position, logs it, and integrates from it:
the first tick under a torque is the ROS-free simulator's from that q0."""

import numpy as np
from simulator_driver_harness import LockstepDriver, run_ticks

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.initial import initial_configuration
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

Q0 = [0.3, 1.2, -0.9]
TORQUE = [4.0, -2.0, 1.0]


def test_simulator_starts_at_the_given_joint_positions(nodes, ros_env):
    arm = load_arm_model()
    optimum = initial_configuration(arm, x0=np.array([0.2, 0.0]))
    assert np.abs(optimum - Q0).max() > 0.1  # the default start is elsewhere
    sim = nodes.start("simulator", "-p", f"initial_joint_positions:={Q0}")
    with LockstepDriver(ros_env, log=lambda: nodes.log_text(sim)) as driver:
        state, _ = driver.wait_for_first_tick()
        assert list(state.position) == Q0
        assert list(state.velocity) == [0.0, 0.0, 0.0]
        assert f"q0 = {Q0} rad" in nodes.log_text(sim)
        state, _ = driver.tick(TORQUE)
    q, dq = run_ticks(ArmSimulator(arm, Wall(), np.array(Q0), dt=4e-5), TORQUE)
    np.testing.assert_allclose(state.position, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(state.velocity, dq, rtol=0, atol=1e-12)
    assert sim.poll() is None
