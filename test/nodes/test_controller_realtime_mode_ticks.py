"""Real-time mode over DDS: a 1 kHz driver's states (stamps 1 ms apart, published at once: only
the stamps count) give a tick on the first state at or after each 4 ms boundary (and on one stamped
0.3 ms early: within half the observed state period), each command computed on the state
predicted ``command_delay`` ahead under the previous command, with the hold point taken at the
first predicted state.  The stamps are 1 s after the epoch, far from the node clock: the measured
"latency" is a clock offset, not used, and says so."""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.runtime.latency import StatePredictor

MS = 1_000_000
T0 = 1_000_000_000
DELAY = 0.002  # s


def test_ticks_on_period_crossings_with_latency_compensation(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "mode:=realtime", "-p", "use_sim_time:=false",
                      "-p", "use_force_feedback:=false", "-p", f"command_delay:={DELAY}",
                      "-p", "stale_timeout_min:=30.0")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        states = {}
        for k in range(29):
            stamp = T0 + k * MS - (300_000 if k == 24 else 0)
            states[stamp] = (Q0 + 0.001 * k, DQ0 + 0.01 * k)
            arm.publish_state(stamp, *states[stamp])
            arm.spin_for(0.005)
        boundaries = [T0 + k * MS for k in range(0, 29, 4)]
        firsts = [T0 + k * MS - (300_000 if k == 24 else 0) for k in range(0, 29, 4)]
        assert arm.spin_until(lambda: arm.stamped and arm.stamped[-1][0] >= firsts[-1], 10.0), arm.stamped
        arm.spin_for(0.2)
        ticks = [s for s, _ in arm.stamped]
        # one tick per period, on a state at or after its boundary (0.3 ms early for the jittered
        # one); normally the first state of the period: a depth-1 reader that lagged under load
        # may have dropped it, then the tick is on the next state it received (never an earlier one)
        period = [int((t - T0 + 500_000) // (4 * MS)) for t in ticks]
        assert period == sorted(set(period)) and len(ticks) >= 6, ticks
        for t, p_ in zip(ticks, period):
            assert t in states and t >= firsts[p_] and t < boundaries[p_] + 4 * MS - 500_000, (t, ticks)
        assert sum(t in firsts for t in ticks) >= 4, ticks  # first states of their periods
        core = expected_controller()
        predictor = StatePredictor(core.arm)
        zero = np.zeros(2)
        previous, hold = np.zeros(3), None
        for stamp, (_, command) in zip(ticks, arm.stamped):  # each on the state it used
            q, dq = states[stamp]
            qp, dqp = predictor.predict(q, dq, previous, zero, DELAY)
            if hold is None:
                hold = TaskReference(end_effector_position(core.arm, qp), zero, zero)
            want = core.compute(qp, dqp, zero, hold, False).tau
            np.testing.assert_allclose(command, want, rtol=0, atol=1e-9)
            previous = want
        # without the prediction the commands would differ
        unpredicted = expected_controller().compute(*states[ticks[-1]], zero, hold, False).tau
        assert np.abs(unpredicted - previous).max() > 1e-3
        assert wait_until(lambda: "not a latency" in nodes.log_text(ctl), 5.0)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
