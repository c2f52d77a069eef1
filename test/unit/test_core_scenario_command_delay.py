"""A command delay in the ROS-free run: the command computed from the state at tick k acts
``command_delay`` later (whole integration steps), the one before it until then.  Checked by
replaying the recorded states with a fresh simulator and the torques the delay says act: the
next recorded state is reproduced to the bit.  Before its time the first command acts (the
arm held at rest at the start: the Panda, under gravity, does not fall for the first delay);
bad delays are refused."""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.scenario import ScenarioConfig, panda_scenario, run_scenario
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


def test_first_command_acts_until_its_time():
    config = ScenarioConfig(duration=0.02, command_delay=0.008)  # two periods
    result = run_scenario(ARM, config)
    q, dq = replay(result, config, 0, [(2 * config.substeps, result.tau[0])])
    np.testing.assert_array_equal(q, result.q[2])
    np.testing.assert_array_equal(dq, result.dq[2])


def test_gravity_arm_held_at_rest_before_the_first_command():
    arm = load_named_arm("panda", "pose")
    config = panda_scenario(arm)
    config.duration, config.command_delay = 0.008, 0.008  # two ticks, the first command late
    result = run_scenario(arm, config)
    # the reference is at rest at t = 0: the first command holds the arm (H q'' ~ 0), no fall
    assert np.abs(result.dq[1]).max() < 1e-4
    data = arm.model.createData()
    H = pin.crba(arm.model, data, result.q[0])
    H = np.triu(H) + np.triu(H, 1).T
    free = np.linalg.solve(H, -pin.computeGeneralizedGravity(arm.model, data, result.q[0]))
    assert np.abs(free).max() * 0.004 > 100 * np.abs(result.dq[1]).max()  # zero torque: falls


def test_delay_rounded_to_integration_steps():
    config = ScenarioConfig(command_delay=0.00203)  # 50.75 steps of 40 us
    assert config.delay_steps == 51


@pytest.mark.parametrize("delay", [-0.001, float("nan"), float("inf"), 2.0])
def test_bad_delay_refused(delay):
    with pytest.raises(ValueError, match="command delay"):
        run_scenario(ARM, ScenarioConfig(duration=0.01, command_delay=delay))
