"""runtime.command_shaper: the command is the torque in the joints order, rate limited from the
last published command; a non-finite torque gives no command (the caller sends the safe one); the
safe command is never rate limited and the next command ramps from it."""

import math

import numpy as np

from ddarm_idic.runtime.command_shaper import CommandShaper

ORDER = [2, 0, 1]  # joints = [joint3, joint1, joint2]: command[i] = tau[ORDER[i]]


def test_joints_order():
    shaper = CommandShaper(ORDER, 0.004)
    command, ok = shaper.computed([1.0, 2.0, 3.0])
    assert ok and command == [3.0, 1.0, 2.0]


def test_rate_limit_moves_at_most_a_step_per_tick_and_reaches_the_torque():
    shaper = CommandShaper([0, 1, 2], 0.004, rate_limit=100.0)  # 0.4 N m per tick
    target = np.array([2.0, -1.0, 0.1])
    sent = [np.zeros(3)]
    for _ in range(10):
        sent.append(np.array(shaper.computed(target)[0]))
    steps = np.abs(np.diff(sent, axis=0))
    assert (steps <= 0.4 + 1e-12).all() and np.isclose(steps.max(), 0.4)
    np.testing.assert_allclose(sent[-1], target)
    np.testing.assert_allclose(sent[1], [0.4, -0.4, 0.1])


def test_safe_command_is_never_delayed_and_the_ramp_restarts_from_it():
    shaper = CommandShaper([0, 1, 2], 0.004, rate_limit=100.0)
    for _ in range(20):
        shaper.computed([5.0, 5.0, 5.0])
    assert shaper.last.tolist() == [5.0, 5.0, 5.0]
    assert shaper.safe([0.0, -3.0, 0.0]) == [0.0, -3.0, 0.0]  # at once, not 0.4 per tick
    command, _ = shaper.computed([5.0, 5.0, 5.0])
    np.testing.assert_allclose(command, [0.4, -2.6, 0.4])


def test_non_finite_torque_gives_no_command():
    shaper = CommandShaper([0, 1, 2], 0.004, rate_limit=100.0)
    shaper.computed([1.0, 1.0, 1.0])
    for bad in ([math.nan, 0.0, 0.0], [0.0, math.inf, 0.0]):
        command, ok = shaper.computed(bad)
        assert command is None and not ok
    np.testing.assert_allclose(shaper.last, [0.4, 0.4, 0.4])  # unchanged
