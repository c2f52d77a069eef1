"""runtime.controller_runtime: staged parameter changes take effect at the next tick, not before:
a tick after new gains were staged equals an independent core controller with those gains, the
one before equals it with the old ones."""

import numpy as np

from scheduler_port import PERIOD_NS, Q0, make
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position

Q1 = Q0 + np.array([0.15, -0.1, 0.1])
DQ1 = np.array([0.1, -0.1, 0.2])


def test_staged_gains_apply_at_the_next_tick():
    # gain_ramp_time 0: the step at the next tick (a ramp: test_runtime_gain_ramp_*.py)
    scheduler, port, logger, _ = make("lockstep", gain_ramp_time=0.0)
    rt = scheduler.rt
    core = IdicController(rt.arm, ImpedanceGains(alpha=0.8, Bd=np.diag([60.0, 60.0]),
                                                 Kd=np.diag([900.0, 900.0]), beta_N=20.0,
                                                 kappa=100.0),
                          torque_limits=np.array([200.0, 100.0, 40.0]))
    zero = np.zeros(2)
    hold = TaskReference(end_effector_position(rt.arm, Q0), zero, zero)
    scheduler.on_state(port.state(0, Q0, np.zeros(3)))  # the hold point: x(Q0)
    scheduler.on_state(port.state(PERIOD_NS, Q1, DQ1))
    before = core.compute(Q1, DQ1, zero, hold, False).tau
    np.testing.assert_allclose(port.commands[-1][1], before, rtol=0, atol=1e-9)

    rt.staging.stage({"Kd": [2000.0, 1500.0], "Bd": [80.0, 5.0, 5.0, 70.0]})
    assert np.array_equal(rt.controller.gains.Kd, np.diag([900.0, 900.0]))  # not yet
    scheduler.on_state(port.state(2 * PERIOD_NS, Q1, DQ1))
    core.gains = ImpedanceGains(alpha=0.8, Bd=np.array([[80.0, 5.0], [5.0, 70.0]]),
                                Kd=np.diag([2000.0, 1500.0]), beta_N=20.0, kappa=100.0)
    after = core.compute(Q1, DQ1, zero, hold, False).tau
    assert np.abs(after - before).max() > 0.5
    np.testing.assert_allclose(port.commands[-1][1], after, rtol=0, atol=1e-9)
    assert "applied ['Bd', 'Kd']" in logger.text()
