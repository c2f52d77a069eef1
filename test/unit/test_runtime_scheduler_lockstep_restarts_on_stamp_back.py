"""runtime.scheduler, lockstep: a state whose stamp went back (a restarted simulator) is a tick
that starts a new tick sequence: it is logged, and what belonged to the old run is forgotten (the
hold point is re-captured where the arm is now, not kept from the old run's first state)."""

import numpy as np

from scheduler_port import PERIOD_NS, Q0, make
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position

Q1 = Q0 + np.array([0.15, -0.1, 0.1])
REST = np.zeros(3)


def test_a_stamp_that_went_back_restarts_the_sequence():
    scheduler, port, logger, _ = make("lockstep")
    arm = scheduler.rt.arm
    core = IdicController(arm, ImpedanceGains(alpha=0.8, Bd=np.diag([60.0, 60.0]),
                                              Kd=np.diag([900.0, 900.0]), beta_N=20.0,
                                              kappa=100.0),
                          torque_limits=np.array([200.0, 100.0, 40.0]))
    zero = np.zeros(2)

    def hold_at(q):
        return TaskReference(end_effector_position(arm, q), zero, zero)

    for k in range(3):
        scheduler.on_state(port.state(k * PERIOD_NS, Q0 if k == 0 else Q1, REST))
    old = core.compute(Q1, REST, zero, hold_at(Q0), False).tau
    np.testing.assert_allclose(port.commands[-1][1], old, rtol=0, atol=1e-9)

    scheduler.on_state(port.state(0, Q1, REST))  # the simulator started again
    assert [stamp for stamp, _ in port.commands] == [0, PERIOD_NS, 2 * PERIOD_NS, 0]
    assert ("state time went back (0.008000 s -> 0.000000 s): restarting the tick sequence"
            in logger.text())
    core.reset()
    new = core.compute(Q1, REST, zero, hold_at(Q1), False).tau
    assert np.abs(new - old).max() > 1.0
    np.testing.assert_allclose(port.commands[-1][1], new, rtol=0, atol=1e-9)
