"""A command delay in the ROS-free run: the command computed from the state at tick k acts
``command_delay`` later (whole integration steps), the one before it until then.  Checked by
replaying the recorded states with a fresh simulator and the torques the delay says act: the
next recorded state is reproduced to the bit.  Zero torque acts before the first command;
bad delays are refused."""

import numpy as np
import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.core.simulation import ArmSimulator

ARM = load_arm_model()


def replay(result, config, k, torques):
    """(q, q') after tick k's period from the recorded state, each (steps, tau) in turn."""
    sim = ArmSimulator(ARM, config.wall, result.q[k], result.dq[k], dt=config.dt)
    for steps, tau in torques:
        sim.set_torque(tau)
        for _ in range(steps):
            sim.step()
    return sim.q, sim.dq


@pytest.mark.parametrize("fraction", [0.5, 1.0, 1.5])
def test_torque_acts_after_the_delay(fraction):
    config = ScenarioConfig(duration=0.2, command_delay=fraction * 0.004)
    N = config.substeps
    D = config.delay_steps
    assert D == round(fraction * N)
    result = run_scenario(ARM, config)
    lag, part = divmod(D, N)  # the command of tick k - lag acts for the first `part` steps
    for k in (lag + 3, 20, 40):
        older, newer = result.tau[k - lag - 1], result.tau[k - lag]
        q, dq = replay(result, config, k, [(part, older), (N - part, newer)])
        np.testing.assert_array_equal(q, result.q[k + 1])
        np.testing.assert_array_equal(dq, result.dq[k + 1])


def test_zero_torque_before_the_first_command():
    config = ScenarioConfig(duration=0.02, command_delay=0.008)  # two periods
    result = run_scenario(ARM, config)
    q, dq = replay(result, config, 0, [(2 * config.substeps, np.zeros(ARM.n))])
    np.testing.assert_array_equal(q, result.q[2])
    np.testing.assert_array_equal(dq, result.dq[2])
    # the undelayed run moves in its first period (the command acts at once)
    undelayed = run_scenario(ARM, ScenarioConfig(duration=0.02))
    assert not np.array_equal(undelayed.q[2], result.q[2])


def test_delay_rounded_to_integration_steps():
    config = ScenarioConfig(command_delay=0.00203)  # 50.75 steps of 40 us
    assert config.delay_steps == 51


@pytest.mark.parametrize("delay", [-0.001, float("nan"), float("inf"), 2.0])
def test_bad_delay_refused(delay):
    with pytest.raises(ValueError, match="command delay"):
        run_scenario(ARM, ScenarioConfig(duration=0.01, command_delay=delay))
