"""runtime.tick_rules: the lockstep rule (one tick per control period of state time, re-sends only
when the simulator demonstrably lacks the command, no wall time) and the realtime rule (the first
state at or after each period boundary, a jittery stamp just before it included)."""

from ddarm_idic.runtime.tick_rules import (
    IGNORE, RESEND, RESEND_AFTER, RESTART, TICK, LockstepTickRule, PeriodCrossingTickRule,
)

P = 4_000_000
STEP = 40_000


def test_lockstep_one_tick_per_period_and_steps_ignored():
    rule = LockstepTickRule(P, STEP)
    assert rule.decide(0) == TICK
    rule.done(0)
    for k in range(1, 100):
        assert rule.decide(k * STEP) == IGNORE  # integration steps between ticks
    assert rule.decide(P) == TICK
    rule.done(P)
    assert rule.decide(2 * P - STEP // 2) == TICK  # one period minus half a step
    rule.done(2 * P - STEP // 2)
    assert rule.decide(P // 2) == RESTART  # time went back: a restarted simulator


def test_lockstep_a_rejected_tick_state_is_tried_again_when_republished():
    rule = LockstepTickRule(P, STEP)
    rule.decide(0)
    rule.done(0)
    assert rule.decide(P) == TICK  # ... rejected by the caller: done() not called
    assert rule.decide(P) == TICK  # the simulator re-publishes it: tried again


def test_lockstep_out_of_phase_stamp_seen_twice_is_a_tick():
    rule = LockstepTickRule(P, STEP)
    rule.decide(0)
    rule.done(0)
    assert rule.decide(P // 2) == IGNORE
    assert rule.decide(P // 2) == TICK  # a waiting simulator re-publishing its (other) tick


def test_lockstep_resend_only_after_repeated_republications():
    rule = LockstepTickRule(P, STEP)
    rule.decide(0)
    rule.done(0, matched=True)
    decisions = [rule.decide(0) for _ in range(2 * RESEND_AFTER)]
    expected = ([IGNORE] * (RESEND_AFTER - 1) + [RESEND]) * 2
    assert decisions == expected


def test_lockstep_resend_at_once_when_the_command_had_no_subscriber():
    rule = LockstepTickRule(P, STEP)
    rule.decide(0)
    rule.done(0, matched=False)  # published before discovery matched the simulator: lost
    assert rule.decide(0) == RESEND
    rule.resent(matched=True)
    assert rule.decide(0) == IGNORE


def test_lockstep_pending_tick_ignores_its_republications():
    rule = LockstepTickRule(P, STEP)
    rule.decide(0)
    rule.done(0)
    assert rule.decide(P) == TICK
    rule.wait(P)
    assert rule.decide(P) == IGNORE and rule.decide(P) == IGNORE
    rule.done(P)
    assert rule.last == P


def test_realtime_first_state_at_or_after_each_boundary():
    rule = PeriodCrossingTickRule(P)
    ticks = []
    for stamp in range(3_300_000, 40_000_000, 1_000_000):  # a 1 kHz driver, arbitrary phase
        if rule.decide(stamp, 500_000) == TICK:
            rule.done(stamp, 500_000)
            ticks.append(stamp)
    assert ticks[0] == 3_300_000  # the first state; the grid starts there
    assert [b - a for a, b in zip(ticks, ticks[1:])] == [P] * (len(ticks) - 1)


def test_realtime_jittery_stamp_just_before_the_boundary_takes_it():
    rule = PeriodCrossingTickRule(P)
    rule.decide(0)
    rule.done(0, 2_000_000)
    # a 250 Hz driver (tolerance: half its period) stamping 1 us early
    assert rule.decide(P - 1_000, 2_000_000) == TICK
    rule.done(P - 1_000, 2_000_000)
    assert rule.next_boundary == 2 * P
    assert rule.decide(2 * P + 1_000, 2_000_000) == TICK


def test_realtime_gap_and_restart():
    rule = PeriodCrossingTickRule(P)
    rule.decide(0)
    rule.done(0)
    assert rule.decide(P + 1) == TICK
    rule.done(P + 1)
    assert rule.decide(P + 1) == IGNORE  # a re-publication
    assert rule.decide(10 * P + 7) == TICK  # after a gap: one tick, the grid kept
    rule.done(10 * P + 7)
    assert rule.next_boundary == 11 * P
    assert rule.decide(3 * P) == RESTART
    rule.done(3 * P, restart=True)
    assert rule.origin == 3 * P and rule.next_boundary == 4 * P
