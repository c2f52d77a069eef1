"""runtime.reference_source: the newest valid input drives, applied at the next tick at that
tick's time; between two ticks only the newest counts; a rejected input changes nothing; a
/idic/reference goes to the joiner at once while the reference drives, else waits for the tick."""

import numpy as np

from ddarm_idic.core.kinematics import end_effector_position
from reference_source_cases import DT_NS, Q_PLANAR, circle_reference, make_source, planar

ZERO = np.zeros(3)


def test_the_newest_input_between_two_ticks_drives():
    arm = planar()
    source = make_source(arm)
    hold = end_effector_position(arm, Q_PLANAR)
    ref, _, _, switch, _ = source.sample(0, Q_PLANAR, ZERO)
    assert switch is None and source.source == "reference"
    np.testing.assert_array_equal(ref.x, hold)

    # a pose, then a twist before the next tick: the twist drives, the pose is never planned
    assert source.offer_pose("base_link", (0.4, 0.1, 0.0), (0, 0, 0, 1)) is None
    assert source.offer_twist("base_link", (0.0, 0.1, 0.0), ZERO) is None
    assert source.pending == "target_twist"
    ref, secondary, _, switch, _ = source.sample(DT_NS, Q_PLANAR, ZERO)
    assert switch.source == "target_twist" and switch.previous == "reference"
    assert switch.tick_ns == DT_NS and secondary
    assert source.source == "target_twist" and source.stream.mode == "twist"
    np.testing.assert_array_equal(ref.x, hold)  # planned from the hold at this tick, at rest
    assert not ref.dx.any()
    ref, *_ = source.sample(2 * DT_NS, Q_PLANAR, ZERO)
    assert ref.dx[1] > 0.0 and ref.dx[0] == 0.0  # along +y only: no pose target behind it


def test_a_rejected_input_changes_nothing():
    arm = planar()
    source = make_source(arm)
    source.sample(0, Q_PLANAR, ZERO)
    assert source.offer_pose("base_link", (0.3, 0.0, 0.0), (0, 0, 0, 1)) is None
    source.sample(DT_NS, Q_PLANAR, ZERO)
    for why in (source.offer_pose("world", (0.4, 0.0, 0.0), (0, 0, 0, 1)),
                source.offer_pose("base_link", (np.nan, 0.0, 0.0), (0, 0, 0, 1)),
                source.offer_pose("base_link", (0.4, 0.0, 0.0), (0, 0, np.inf, 1)),
                source.offer_twist("base_link", (0.0, np.inf, 0.0), ZERO),
                source.offer_twist("", (0.1, 0.0, 0.0), ZERO)):
        assert why, "accepted"
    assert "not the base frame 'base_link'" in source.offer_pose("world", (0, 0, 0), (0, 0, 0, 1))
    assert "position[0] is not finite" in source.offer_pose("base_link", (np.nan, 0, 0),
                                                            (0, 0, 0, 1))
    assert source.pending is None and source.source == "target_pose"
    for k in range(2, 500):
        ref, *_ = source.sample(k * DT_NS, Q_PLANAR, ZERO)
    np.testing.assert_array_equal(ref.x, [0.3, 0.0])  # the previous target, reached exactly
    # a planar task never reads the quaternion's norm
    assert source.offer_pose("base_link", (0.3, 0.0, 0.0), (0, 0, 0, 2.0)) is None


def test_a_reference_waits_for_the_tick_only_while_a_stream_drives():
    arm = planar()
    source = make_source(arm)
    first, second = circle_reference(), circle_reference()
    source.set_reference(first, 0)  # the reference drives: to the joiner at once, as always
    assert source.targets.joiner.reference is first and source.pending is None
    source.sample(0, Q_PLANAR, ZERO)
    assert source.offer_pose("base_link", (0.3, 0.0, 0.0), (0, 0, 0, 1)) is None
    source.sample(DT_NS, Q_PLANAR, ZERO)
    assert source.source == "target_pose"
    source.set_reference(second, 0)  # a stream drives: waits for the tick ...
    assert source.pending == "reference" and source.targets.joiner.reference is first
    assert source.offer_pose("base_link", (0.35, 0.0, 0.0), (0, 0, 0, 1)) is None
    source.sample(2 * DT_NS, Q_PLANAR, ZERO)  # ... and a newer pose replaced it
    assert source.source == "target_pose" and source.targets.joiner.reference is first
    source.set_reference(second, 0)
    _, secondary, event, switch, _ = source.sample(3 * DT_NS, Q_PLANAR, ZERO)
    assert switch.source == "reference" and switch.previous == "target_pose" and secondary
    assert source.targets.joiner.reference is second
    assert event.kind == "reference" and event.from_state and event.plan is not None


def test_the_twist_timeout_counts_from_the_tick_that_applied_it():
    arm = planar()
    source = make_source(arm, timeout=0.1)
    source.sample(0, Q_PLANAR, ZERO)
    source.offer_twist("base_link", (0.05, 0.0, 0.0), ZERO)  # arrives "late": applied at tick 10
    events = {}
    for k in range(1, 200):
        if k == 10:
            source.offer_twist("base_link", (0.05, 0.0, 0.0), ZERO)
        _, _, _, _, event = source.sample(k * DT_NS, Q_PLANAR, ZERO)
        if event is not None:
            events[k] = event
    stops = [k for k, e in events.items() if e.mode == "stopping"]
    # the last twist at tick 10 (40 ms): stopping at the first tick more than 100 ms later
    assert stops == [36], events
    assert events[36].last_twist_ns == 10 * DT_NS
    assert [e.mode for e in events.values()] == ["stopping", "held"]
