"""runtime.control_loop: one tick.  Without a horizon the command is the core's torque for the
state and the target (an independent IdicController, reordered to the joints order); with one,
the core's torque at the predicted state and the reference at t + h, while the published error
is that of the measured state at its own stamp; a singular state and a non-finite torque give the
safe command."""

import numpy as np

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.trajectory import CirclePath
from ddarm_idic.runtime.command_shaper import CommandShaper
from ddarm_idic.runtime.control_loop import ControlLoop
from ddarm_idic.runtime.latency import StatePredictor
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner
from ddarm_idic.runtime.safe_command import SafeCommand

Q0 = np.array([1.4265, -2.1990, -1.1685])
DQ0 = np.array([0.3, -0.2, 0.5])
ORDER = [2, 0, 1]
MS = 1_000_000


def make(safe_kind="hold"):
    arm = load_arm_model(gravity=[0.0, -9.81, 0.0])  # gravity in the plane: hold is not zero
    loop = ControlLoop(arm, IdicController(arm), ReferenceJoiner(2, position_tolerance=1.0,
                                                                 velocity_tolerance=10.0),
                       CommandShaper(ORDER, 0.004), SafeCommand(arm, safe_kind, [10.0, 5.0, 1.0]),
                       StatePredictor(arm))
    return arm, loop


def circle():
    path = CirclePath()
    times = np.arange(0.0, path.duration + 1e-9, 0.004)
    s = [path.sample(t) for t in times]
    return path, SampledReference(times, *(np.array([p[j] for p in s]) for j in range(3)))


def test_tick_is_the_core_torque_in_joints_order():
    arm, loop = make()
    core = IdicController(arm)
    f = np.array([3.0, -2.0])
    result = loop.tick(Q0, DQ0, f, 0)
    hold = TaskReference(end_effector_position(arm, Q0), np.zeros(2), np.zeros(2))
    want = core.compute(Q0, DQ0, f, hold, False).tau
    assert result.failure is None and result.event.kind == "hold"
    np.testing.assert_allclose(result.command, want[ORDER], rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.error, result.out.e)


def test_horizon_predicts_the_state_and_samples_the_reference_ahead():
    arm, loop = make()
    path, ref = circle()
    loop.joiner.set_reference(ref, 0)
    t, h = 1500 * MS, 1_200_000
    x, dx = path.sample(1.5)[:2]
    loop.tick(Q0, DQ0, np.zeros(2), t - 4 * MS)  # a previous command: the torque acting now
    tau_prev = loop.previous_torque()
    assert np.abs(tau_prev).max() > 1.0
    result = loop.tick(Q0, DQ0, np.zeros(2), t, horizon_ns=h)
    qp, dqp = StatePredictor(arm).predict(Q0, DQ0, tau_prev, np.zeros(2), h * 1e-9)
    core = IdicController(arm)
    core.previous_V = None
    core.compute(Q0, DQ0, np.zeros(2), TaskReference(*ref.sample((t - 4 * MS) * 1e-9)), True)
    want = core.compute(qp, dqp, np.zeros(2), TaskReference(*ref.sample((t + h) * 1e-9)), True)
    np.testing.assert_allclose(result.command, want.tau[ORDER], rtol=0, atol=1e-9)
    assert result.reference_time_ns == t + h
    # the published error is the measured one: x_d(t) - x(q), not the predicted state's
    np.testing.assert_allclose(result.error, ref.sample(t * 1e-9)[0] - end_effector_position(arm, Q0),
                               atol=1e-12)
    assert np.abs(result.error - result.out.e).max() > 1e-4


def test_singular_state_and_non_finite_torque_give_the_safe_command():
    arm, loop = make("hold")
    straight = np.zeros(3)
    result = loop.tick(straight, DQ0, np.zeros(2), 0)
    assert result.out is None and result.failure.startswith("singular")
    want = SafeCommand(arm, "hold", [10.0, 5.0, 1.0]).torque(straight, DQ0)
    np.testing.assert_allclose(result.command, want[ORDER], atol=1e-12)
    result = loop.tick(Q0, np.array([1e200, 0.0, 0.0]), np.zeros(2), 4 * MS)  # finite in, NaN out
    assert result.failure.startswith("non-finite") and np.isfinite(result.command).all()
    want = SafeCommand(arm, "hold", [10.0, 5.0, 1.0]).torque(Q0, np.array([1e200, 0.0, 0.0]))
    np.testing.assert_allclose(result.command, want[ORDER])
    _, loop = make("zero_torque")
    assert loop.tick(Q0, np.array([1e200, 0.0, 0.0]), np.zeros(2), 0).command == [0.0, 0.0, 0.0]
