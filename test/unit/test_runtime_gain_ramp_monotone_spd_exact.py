"""runtime.gain_staging.GainRamp: a gain change sampled at every 250 Hz tick moves each entry
monotonically from the old to the new value, stays SPD with its smallest eigenvalue at least the
smaller of the two ends' (concavity of lambda_min along a convex combination), is the old gains at
the first tick, halfway at half the ramp time (s(1/2) = 1/2), and the new gains exactly from
gain_ramp_time on.  A change during a ramp restarts it from the gains of the last tick (no jump)
and reaches the new target a full ramp time later; gain_ramp_time 0 is a step, and so is a change
before the first tick of a tick sequence (nothing to bump from)."""

import numpy as np

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.runtime.gain_staging import GainRamp, ramp_fraction

PERIOD_NS = 4_000_000
RAMP_NS = 500_000_000
T0 = 1_000_000_000  # the first tick that sees the change


def rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


OLD = ImpedanceGains(alpha=0.8, Bd=np.diag([60.0, 60.0]), Kd=np.diag([900.0, 900.0]))
# Kd 900 -> 3000 on x; on y 900 -> 300 along rotated axes: K1 - K0 is indefinite
K1 = rotation(0.6) @ np.diag([3000.0, 300.0]) @ rotation(0.6).T
NEW = ImpedanceGains(alpha=0.5, Bd=np.diag([80.0, 40.0]), Kd=K1)


def sampled(ramp, start_ns, ticks):
    return [ramp.at(start_ns + k * PERIOD_NS) for k in range(ticks)]


def test_ramp_is_monotone_spd_and_exact_at_the_end():
    ramp = GainRamp(OLD, RAMP_NS)
    assert ramp.at(T0 - PERIOD_NS) is OLD
    ramp.set_target(NEW)
    ticks = RAMP_NS // PERIOD_NS + 10
    gains = sampled(ramp, T0, ticks)
    assert gains[0].Kd is not NEW.Kd and np.array_equal(gains[0].Kd, OLD.Kd)  # s(0) = 0
    fresh = GainRamp(OLD, RAMP_NS)
    fresh.at(T0 - PERIOD_NS)
    fresh.set_target(NEW)
    fresh.at(T0)
    half = fresh.at(T0 + RAMP_NS // 2)
    np.testing.assert_allclose(half.Kd, 0.5 * (OLD.Kd + NEW.Kd), rtol=0, atol=1e-9)
    assert abs(half.alpha - 0.65) < 1e-12
    end = RAMP_NS // PERIOD_NS  # the tick at t0 + gain_ramp_time
    assert all(g is NEW for g in gains[end:])  # exactly the target, from then on
    assert all(g is not NEW for g in gains[:end])
    floor = min(np.linalg.eigvalsh(OLD.Kd)[0], np.linalg.eigvalsh(NEW.Kd)[0])
    for name in ("Kd", "Bd"):
        series = np.array([getattr(g, name) for g in gains])
        step = np.diff(series, axis=0)
        direction = np.sign(getattr(NEW, name) - getattr(OLD, name))
        assert (step * direction >= -1e-9).all(), name  # each entry moves toward its end only
        eig = np.array([np.linalg.eigvalsh(K) for K in series])
        assert (eig[:, 0] > 0).all(), name
        if name == "Kd":
            assert eig[:, 0].min() >= floor - 1e-9
            assert np.abs(series - series.transpose(0, 2, 1)).max() == 0.0  # symmetric
    alpha = np.array([g.alpha for g in gains])
    assert (np.diff(alpha) <= 0).all() and 0.5 <= alpha.min() and alpha.max() <= 0.8
    # beta_N and kappa did not change: kept as they were, not re-computed
    assert all(g.beta_N == OLD.beta_N and g.kappa == OLD.kappa for g in gains)
    assert np.abs(np.diff(alpha)).max() <= 1.5 * 0.3 * PERIOD_NS / RAMP_NS + 1e-12  # s' <= 3/2


def test_change_during_a_ramp_restarts_from_the_current_gains():
    ramp = GainRamp(OLD, RAMP_NS)
    ramp.at(T0 - PERIOD_NS)
    ramp.set_target(NEW)
    gains = sampled(ramp, T0, 50)  # 0.2 s into the ramp
    last = gains[-1]
    assert 0 < ramp_fraction(49 * PERIOD_NS / RAMP_NS) < 1 and ramp.ramping
    third = ImpedanceGains(alpha=0.8, Bd=np.diag([60.0, 60.0]), Kd=np.diag([1500.0, 1500.0]))
    ramp.set_target(third)
    t1 = T0 + 50 * PERIOD_NS
    again = sampled(ramp, t1, RAMP_NS // PERIOD_NS + 1)
    assert again[0].Kd is last.Kd or np.array_equal(again[0].Kd, last.Kd)  # no jump
    steps = [np.abs(b.Kd - a.Kd).max() for a, b in zip([last] + again, again)]
    assert max(steps) < 1.5 * np.abs(third.Kd - last.Kd).max() * PERIOD_NS / RAMP_NS + 1e-9
    assert again[-1] is third  # a full ramp time after the restart
    assert again[-2] is not third


def test_zero_ramp_time_and_no_tick_yet_are_a_step():
    ramp = GainRamp(OLD, 0)
    ramp.set_target(NEW)
    assert ramp.at(T0) is NEW and not ramp.ramping
    # before the first tick (and after a restart of the tick sequence) nothing to bump from
    ramp = GainRamp(OLD, RAMP_NS)
    ramp.set_target(NEW)
    assert ramp.at(T0) is NEW and not ramp.ramping
    ramp.finish(restart=True)
    ramp.set_target(OLD)
    assert ramp.at(0) is OLD
    # a ramp in progress keeps its duration when gain_ramp_time changes
    ramp = GainRamp(OLD, RAMP_NS)
    ramp.at(T0 - PERIOD_NS)
    ramp.set_target(NEW)
    first = ramp.at(T0)
    ramp.ramp_time_ns = 0
    mid = ramp.at(T0 + RAMP_NS // 2)
    assert np.array_equal(first.Kd, OLD.Kd)
    np.testing.assert_allclose(mid.Kd, 0.5 * (OLD.Kd + NEW.Kd), rtol=0, atol=1e-9)
    assert ramp.at(T0 + RAMP_NS) is NEW
