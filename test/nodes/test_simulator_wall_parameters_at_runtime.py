"""wall_position, wall_stiffness and wall_enabled set at runtime act between two steps: the
waiting tick is re-published with the new wall's force f = K_e (x - wall) along +x (base
frame) at the same stamp, and the next control period is integrated against the new wall
(the ROS-free simulator with that wall from the same state); disabled, the force is zero and
the arm moves free."""

import numpy as np
from simulator_driver_harness import TICK_NS, LockstepDriver, base_force, run_ticks

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

WALL, STIFFNESS = 0.15, 1000.0  # 5 cm inside the start point x0 = (0.2, 0): 50 N
TORQUE = [3.0, -1.0, 0.5]


def pushing(wrench):
    f = wrench.wrench.force
    return (f.x, f.y, f.z) != (0.0, 0.0, 0.0)


def test_wall_parameters_take_effect_at_the_waiting_tick(nodes, ros_env):
    arm = load_arm_model()
    sim = nodes.start("simulator")  # the default wall at 0.65 m: free at the start
    with LockstepDriver(ros_env, log=lambda: nodes.log_text(sim)) as driver:
        state, wrench = driver.wait_for_first_tick()
        q0 = np.array(state.position)
        np.testing.assert_array_equal(base_force(arm, state, wrench), 0.0)

        seen = driver.wrench_count(0)
        results = driver.set_parameters("simulator", {"wall_position": WALL, "wall_stiffness": STIFFNESS})
        assert [r.successful for r in results] == [True, True], [r.reason for r in results]
        wrench = driver.republished_wrench(0, seen, pushing)  # the tick re-published with the new wall
        x = end_effector_position(arm, q0)
        np.testing.assert_allclose(base_force(arm, state, wrench), [STIFFNESS * (x[0] - WALL), 0.0, 0.0],
                                   rtol=1e-9, atol=1e-9)
        pushed, wrench_1 = driver.tick(TORQUE)

        t = driver.k * TICK_NS
        seen = driver.wrench_count(t)
        assert driver.set_parameters("simulator", {"wall_enabled": False})[0].successful
        driver.republished_wrench(t, seen, lambda w: not pushing(w))  # zero force, same stamp
        free, wrench_2 = driver.tick(TORQUE)

    reference = ArmSimulator(arm, Wall(position=WALL, stiffness=STIFFNESS), q0, dt=4e-5)
    q, dq = run_ticks(reference, TORQUE)
    np.testing.assert_allclose(pushed.position, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pushed.velocity, dq, rtol=0, atol=1e-12)
    x = end_effector_position(arm, q)
    assert x[0] > WALL  # still in contact: the force of the tick is the wall's
    np.testing.assert_allclose(base_force(arm, pushed, wrench_1), [STIFFNESS * (x[0] - WALL), 0.0, 0.0],
                               rtol=1e-6, atol=1e-9)
    free_run = ArmSimulator(arm, Wall(position=WALL, stiffness=STIFFNESS), q0, dt=4e-5)
    run_ticks(free_run, TORQUE)
    free_run.wall = None
    q, dq = run_ticks(free_run, TORQUE)
    np.testing.assert_allclose(free.position, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(free.velocity, dq, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(base_force(arm, free, wrench_2), 0.0)
    # the wall would have mattered for that period
    with_wall = ArmSimulator(arm, Wall(position=WALL, stiffness=STIFFNESS), q0, dt=4e-5)
    q_wall, _ = run_ticks(with_wall, TORQUE, ticks=2)
    assert np.abs(q_wall - q).max() > 1e-6
    assert sim.poll() is None
