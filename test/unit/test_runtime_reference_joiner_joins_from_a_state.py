"""runtime.reference_joiner.join_from: the next check joins the new reference from the given
reference state (x, x', x'') instead of the arm — exactly that state at the tick, the
reference's own state at t0 + T, within the join limits — and plans a join even when the state
is within the tolerances of the target (a tracked-as-is jump of up to 1 mm would be a step)."""

import numpy as np
import pytest

from ddarm_idic.core.reference import SampledReference
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner, describe

MS = 1_000_000


def line(start_x=0.3, speed=0.1):
    times = np.linspace(0.0, 4.0, 1001)
    x = np.stack((start_x + speed * times, np.zeros_like(times)), axis=1)
    return SampledReference(times, x, np.tile((speed, 0.0), (1001, 1)), np.zeros((1001, 2)))


def test_join_starts_at_the_given_state_and_meets_the_reference():
    joiner = ReferenceJoiner(2, max_speed=0.5, max_acceleration=2.0)
    joiner.set_reference(line(), 0)
    state = (np.array([0.25, 0.05]), np.array([0.0, 0.2]), np.array([0.5, -1.0]))
    joiner.join_from(state)
    arm = lambda: pytest.fail("the arm is not asked")  # noqa: E731
    x, dx, ddx, secondary, event = joiner.sample(100 * MS, arm)
    for got, want in zip((x, dx, ddx), state):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert secondary and event.from_state and event.plan.within_limits
    assert "the reference state is" in describe(event) and "joined from the reference state" in \
        describe(event)
    end = event.plan.join.end_ns
    speeds = [np.linalg.norm(joiner.sample(t, arm)[1]) for t in range(100 * MS, end, 4 * MS)]
    assert max(speeds) <= 0.5 * (1 + 1e-6)
    x, dx, ddx, _, _ = joiner.sample(end, arm)
    want = line().sample(end * 1e-9)
    np.testing.assert_allclose(x, want[0], atol=1e-12)
    np.testing.assert_allclose(dx, want[1], atol=1e-12)


def test_a_state_within_the_tolerances_is_still_joined():
    joiner = ReferenceJoiner(2, position_tolerance=0.001, velocity_tolerance=0.01)
    joiner.set_reference(line(), 0)
    on = line().sample(0.2)
    state = (on[0] + (0.0005, 0.0), on[1], np.zeros(2))  # 0.5 mm off: the arm would be tracked
    joiner.join_from(state)
    x, _, _, _, event = joiner.sample(200 * MS, lambda: None)
    assert event.plan is not None and event.from_state
    np.testing.assert_allclose(x, state[0], rtol=0, atol=1e-12)


def test_resume_forgets_the_state_and_set_reference_needs_to_come_first():
    joiner = ReferenceJoiner(2)
    with pytest.raises(ValueError):
        joiner.join_from((np.zeros(2), np.zeros(2), np.zeros(2)))
    joiner.set_reference(line(), 0)
    joiner.join_from((np.zeros(2), np.zeros(2), np.zeros(2)))
    joiner.resume(after_stale=True)  # after a stale period the arm counts
    assert not joiner.joins_from_state
    x, _, _, _, event = joiner.sample(0, lambda: (np.array([0.3, 0.0]), np.array([0.1, 0.0])))
    assert not event.from_state and event.plan is None  # the arm is on the line: tracked as is
