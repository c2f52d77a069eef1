"""runtime.reference_joiner: a target that never jumps.  A reference on the arm is tracked as is;
a late one, a far one or a replacement is joined from the arm's position and velocity with x_d,
x_d', x_d'' continuous at both ends (checked against the target and by finite differences),
within the speed and acceleration limits (or the ends' own), then tracked exactly; a hold point
re-captured after a stale period brings a moving arm to rest within the limits."""

import numpy as np

from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.trajectory import CirclePath
from ddarm_idic.runtime.reference_joiner import (
    QuinticJoin, ReferenceJoiner, describe, plan_join, quintic_coefficients,
)

MS = 1_000_000
S = 1_000_000_000
PATH = CirclePath()  # the paper's circle: (0.2, 0) at t = 0, 6 s, peak speed 0.43 m/s


def circle_reference(rate=250.0):
    times = np.arange(0.0, PATH.duration + 1e-9, 1.0 / rate)
    samples = [PATH.sample(t) for t in times]
    return SampledReference(times, *(np.array([s[j] for s in samples]) for j in range(3)))


def run(joiner, t0_ns, x, v, seconds, step_ns=4 * MS):
    """Samples of the target every tick for ``seconds`` from t0, the arm state given once."""
    out, first = [], None
    for k in range(int(seconds * S / step_ns) + 1):
        t = t0_ns + k * step_ns
        xd, dxd, ddxd, secondary, event = joiner.sample(t, lambda: (np.array(x), np.array(v)))
        first = first or event
        out.append((t, xd, dxd, ddxd))
    return out, first


def test_quintic_matches_both_ends():
    start = (np.array([0.1, 0.2]), np.array([0.3, -0.1]), np.array([1.0, 2.0]))
    end = (np.array([0.4, 0.0]), np.array([-0.2, 0.5]), np.array([0.0, -1.0]))
    join = QuinticJoin(5 * S, 0.8, start, end)
    for t, want in ((5 * S, start), (join.end_ns, end)):
        for got, expected in zip(join.sample(t), want):
            np.testing.assert_allclose(got, expected, atol=1e-12)
    # finite differences: x' and x'' are the derivatives of x (independent of the closed forms)
    h = 1e-6
    t = 5 * S + 300 * MS
    xm, x0, xp = (join.sample(t + int(d * 1e9))[0] for d in (-h, 0.0, h))
    np.testing.assert_allclose((xp - xm) / (2 * h), join.sample(t)[1], rtol=1e-5)
    np.testing.assert_allclose((xp - 2 * x0 + xm) / h**2, join.sample(t)[2], rtol=1e-3)
    assert quintic_coefficients(np.array([0.5, 1.0]), start, (np.stack([end[0]] * 2),) * 3).shape == (2, 6, 2)


def test_a_reference_on_the_arm_is_tracked_as_is():
    joiner = ReferenceJoiner(2)
    ref = circle_reference()
    joiner.set_reference(ref, 2 * S)  # starts in 2 s: holds its first point (0.2, 0) until then
    samples, event = run(joiner, 0, [0.2, 0.0], [0.0, 0.0], 3.0)
    assert event.kind == "reference" and event.plan is None and event.lateness_s == -2.0
    for t, xd, dxd, ddxd in samples:
        want = ref.sample((t - 2 * S) * 1e-9)
        for got, expected in zip((xd, dxd, ddxd), want):
            np.testing.assert_array_equal(got, expected)


def test_a_late_reference_is_joined_within_the_limits_then_tracked():
    joiner = ReferenceJoiner(2, max_speed=0.5, max_acceleration=2.0)
    ref = circle_reference()
    joiner.set_reference(ref, 0)
    t0 = 1 * S  # the path started 1 s before its first tick
    samples, event = run(joiner, t0, [0.2, 0.0], [0.0, 0.0], 5.0, step_ns=1 * MS)
    assert event.lateness_s == 1.0 and event.plan is not None and event.plan.within_limits
    assert event.distance_m > 0.05  # the path is 55 mm away after 1 s
    join = event.plan.join
    # starts where the arm is, at rest, with no acceleration: no target jump, no torque step
    t, xd, dxd, ddxd = samples[0]
    np.testing.assert_allclose(xd, [0.2, 0.0], atol=1e-12)
    np.testing.assert_allclose(dxd, 0.0, atol=1e-12)
    np.testing.assert_allclose(ddxd, 0.0, atol=1e-9)
    # speed and acceleration from finite differences of x_d over the whole 5 s
    x = np.array([s[1] for s in samples])
    dt = 1e-3
    speed = np.linalg.norm(np.diff(x, axis=0), axis=1) / dt
    accel = np.linalg.norm(np.diff(x, 2, axis=0), axis=1) / dt**2
    path_peak = max(np.linalg.norm(PATH.sample(t)[1]) for t in np.linspace(0, 6, 601))
    assert speed.max() <= max(0.5, path_peak) * 1.01
    joining = [i for i, s in enumerate(samples[:-2]) if s[0] < join.end_ns]
    assert accel[joining].max() <= 2.0 * 1.02
    # after the join: the reference itself, exactly
    after = [s for s in samples if s[0] >= join.end_ns]
    assert after and join.duration_s < 1.0  # met 1.7 s into the path, before the wall (2.7 s)
    for t, xd, dxd, ddxd in after:
        np.testing.assert_array_equal(xd, ref.sample(t * 1e-9)[0])
    # and continuous where the join hands over (no step in x_d, x_d', x_d'')
    i = len(samples) - len(after)
    for k in (1, 2, 3):
        assert np.linalg.norm(samples[i][k] - samples[i - 1][k]) < [0, 1e-3, 1e-2, 0.1][k]
    assert "first used 1.000 s after its start time" in describe(event)
    assert "joined from the arm" in describe(event)


def test_a_replacing_reference_starts_from_the_arm_with_the_previous_acceleration():
    joiner = ReferenceJoiner(2)
    ref = circle_reference()
    joiner.set_reference(ref, 0)
    run(joiner, 0, [0.2, 0.0], [0.0, 0.0], 0.0)
    t1 = 2 * S
    x1, v1, a1 = ref.sample(2.0)
    joiner.sample(t1 - 4 * MS, lambda: (x1, v1))  # tracking: the last target's acceleration
    a_prev = joiner.target_at(t1 - 4 * MS)[2]
    moved = SampledReference(ref.times, ref.positions + [0.0, 0.05], ref.velocities, ref.accelerations)
    joiner.set_reference(moved, 0)
    xd, dxd, ddxd, _, event = joiner.sample(t1, lambda: (x1, v1))
    assert event.plan is not None and abs(event.distance_m - 0.05) < 1e-9
    np.testing.assert_allclose(xd, x1, atol=1e-12)
    np.testing.assert_allclose(dxd, v1, atol=1e-12)
    np.testing.assert_allclose(ddxd, a_prev, atol=1e-9)


def test_hold_recaptured_after_a_stale_period_stops_a_moving_arm():
    joiner = ReferenceJoiner(2, max_acceleration=0.5)
    _, event = run(joiner, 0, [0.3, 0.1], [0.0, 0.0], 0.0)
    assert event.kind == "hold" and event.plan is None
    np.testing.assert_array_equal(joiner.hold, [0.3, 0.1])
    joiner.resume(after_stale=True)
    v = np.array([0.2, -0.1])
    samples, event = run(joiner, 10 * S, [0.35, 0.12], v, 2.0, step_ns=1 * MS)
    assert event.kind == "hold" and event.after_stale and event.plan.within_limits
    join = event.plan.join
    np.testing.assert_allclose(samples[0][2], v, atol=1e-12)  # from the arm's velocity
    x = np.array([s[1] for s in samples])
    accel = np.linalg.norm(np.diff(x, 2, axis=0), axis=1) / 1e-6
    assert accel.max() <= 0.5 * 1.02
    end = [s for s in samples if s[0] >= join.end_ns]
    np.testing.assert_allclose(end[-1][1], joiner.hold, atol=1e-12)
    np.testing.assert_array_equal(end[-1][2], 0.0)
    # the hold is ahead of the arm along its velocity: it stops, never turns back
    assert np.dot(joiner.hold - [0.35, 0.12], v) > 0
    assert (np.diff(x, axis=0) @ v >= -1e-12).all()
    # a hold re-captured at rest is where the arm is
    joiner.resume(after_stale=True)
    _, event = run(joiner, 20 * S, [0.1, 0.2], [0.0, 0.001], 0.0)
    assert event.plan is None
    np.testing.assert_array_equal(joiner.hold, [0.1, 0.2])


def test_unreachable_limits_give_the_least_violating_join():
    start = (np.zeros(2), np.zeros(2), np.zeros(2))
    far = lambda T: (np.array([1.0e3, 0.0]), np.zeros(2), np.zeros(2))  # noqa: E731  1 km away
    plan = plan_join(0, start, far, 0.25, 1.0)
    assert not plan.within_limits and plan.join.duration_s >= 29.0
