"""The stability verdict (:mod:`ddarm_idic.analysis.stability`) against synthetic signals
whose answer is known by construction: a contact force settling with a decaying
oscillation is stable, one whose oscillation grows is unstable, a steady oscillation or a
bouncing contact chatters; a torque swinging over the actuator's range is unstable, a small
steady torque ripple chatters; a runaway error and a non-finite value are unstable; a
steadily saturated joint is noted but stays stable.  The oscillation measure itself gives
the amplitude of a sinusoid on a quadratic trend."""

import numpy as np
import pytest

from ddarm_idic.analysis.stability import LIMITS, assess, oscillation

T_SIM = np.arange(1, 25001) * 4e-5  # 1 s at 25 kHz
TICKS = np.arange(250) * 4e-3  # 250 Hz
LIMITS_NM = np.array([200.0, 100.0, 40.0])
CONTACT = (0.3, 0.9)  # s: the force's contact phase
F_MEAN = 50.0


def smooth_torque():
    return np.column_stack([10.0 * np.sin(2 * np.pi * 0.5 * TICKS) + k for k in range(3)])


def force(amplitude):
    """|f|: 0 outside CONTACT, else a smooth bump + amplitude(t) sin(2 pi 80 t), >= 0."""
    f = np.zeros_like(T_SIM)
    inside = (T_SIM >= CONTACT[0]) & (T_SIM <= CONTACT[1])
    s = T_SIM[inside] - CONTACT[0]
    bump = F_MEAN * (0.8 + 0.4 * np.sin(np.pi * s / (CONTACT[1] - CONTACT[0])))
    f[inside] = np.maximum(bump + amplitude(s) * np.sin(2 * np.pi * 80.0 * s), 0.0)
    return f


def verdict(f=None, tau=None, error=None, finite=True):
    f = np.zeros_like(T_SIM) if f is None else f
    tau = smooth_torque() if tau is None else tau
    error = np.full(len(TICKS), 1e-4) if error is None else error
    return assess(TICKS, tau, LIMITS_NM, T_SIM, f, error, finite)


def test_oscillation_is_the_amplitude_about_a_quadratic_trend():
    t = np.linspace(0.0, 0.05, 1251)
    trend = 3.0 + 40.0 * t - 900.0 * t**2
    assert oscillation(t, trend) == pytest.approx(0.0, abs=1e-9)
    ripple = 7.0 * np.sin(2 * np.pi * 200.0 * t)
    assert oscillation(t, trend + ripple) == pytest.approx(7.0, rel=0.01)


def test_decaying_contact_oscillation_is_stable():
    row = verdict(force(lambda s: 0.6 * F_MEAN * np.exp(-s / 0.03)))
    assert row["verdict"] == "stable", row["verdict_reasons"]
    assert row["force_oscillation"] < LIMITS.chatter_force
    assert row["force_oscillation_peak"] < 0.5 and 0.05 < row["force_settling_s"] < 0.3


def test_growing_contact_oscillation_is_unstable():
    row = verdict(force(lambda s: 0.5 * np.exp(s / 0.1)))  # 0.5 N -> 200 N over the contact
    assert row["verdict"] == "unstable", row["verdict_reasons"]
    assert "growing" in row["verdict_reasons"] and row["force_oscillation_growth"] > 2.0


def test_steady_contact_oscillation_chatters():
    row = verdict(force(lambda s: 0.2 * F_MEAN + 0.0 * s))
    assert row["verdict"] == "chatters", row["verdict_reasons"]
    # the last window's mean force is the bump's end, 0.8 F_MEAN
    assert row["force_oscillation"] == pytest.approx(0.2 / 0.8, rel=0.15)
    assert row["lift_offs"] == 0


def test_bouncing_contact_chatters():
    row = verdict(force(lambda s: 2.0 * F_MEAN + 0.0 * s))  # the force drops to 0 every cycle
    assert row["verdict"] == "chatters", row["verdict_reasons"]
    assert row["lift_offs_after_impact"] > 10 and "contact lost" in row["verdict_reasons"]


def test_bouncing_impact_that_settles_is_stable():
    row_force = force(lambda s: 4.0 * F_MEAN * np.exp(-s / 0.1))  # bounces until ~0.13 s
    tau = smooth_torque()
    after = TICKS >= CONTACT[0]
    ripple = 10.0 * np.exp(-(TICKS - CONTACT[0]) / 0.1) * np.sin(2 * np.pi * 60.0 * TICKS)
    tau[after, 2] += ripple[after]  # 25 % of joint 3's limit at the impact, dying out with it
    row = verdict(row_force, tau)
    assert row["lift_offs_after_impact"] >= 1
    assert row["verdict"] == "stable", row["verdict_reasons"]
    assert row["torque_oscillation"] > LIMITS.chatter_torque  # measured, but while settling
    assert row["torque_oscillation_settled"] < LIMITS.chatter_torque


def test_torque_over_the_actuator_range_is_unstable():
    tau = smooth_torque()
    tau[:, 0] = np.clip(300.0 * np.sin(2 * np.pi * 100.0 * TICKS + 0.3), -200.0, 200.0)
    row = verdict(tau=tau)
    assert row["verdict"] == "unstable", row["verdict_reasons"]
    assert row["torque_oscillation"] >= LIMITS.unstable_torque and row["saturated_s"] > 0.1


def test_small_steady_torque_ripple_chatters():
    tau = smooth_torque()
    tau[:, 2] += 0.1 * 40.0 * np.sin(2 * np.pi * 60.0 * TICKS + 0.2)  # 10 % of joint 3's limit
    row = verdict(tau=tau)
    assert row["verdict"] == "chatters", row["verdict_reasons"]
    assert row["torque_oscillation"] == pytest.approx(0.1, rel=0.2)


def test_runaway_error_is_unstable():
    row = verdict(error=np.linspace(0.0, 0.5, len(TICKS)))
    assert row["verdict"] == "unstable" and "position error" in row["verdict_reasons"]


@pytest.mark.parametrize("where", ["force", "torque", "error", "state"])
def test_non_finite_is_unstable(where):
    f, tau, error = force(lambda s: 0.0 * s), smooth_torque(), np.full(len(TICKS), 1e-4)
    if where == "force":
        f[20000] = np.nan
    elif where == "torque":
        tau[100, 1] = np.inf
    elif where == "error":
        error[5] = np.nan
    row = verdict(f, tau, error, finite=where != "state")
    assert row["verdict"] == "unstable" and row["non_finite"] is True


def test_steady_saturation_is_noted_not_a_verdict():
    tau = smooth_torque()
    # joint 3 pushed past its 40 N m and clipped there while 60 sin(pi t) > 40, no oscillation
    tau[:, 2] = np.minimum(60.0 * np.sin(np.pi * TICKS), 40.0)
    at_limit = np.count_nonzero(tau[:, 2] == 40.0) * 4e-3
    row = verdict(tau=tau)
    assert row["saturated_s"] == pytest.approx(at_limit) and at_limit > 0.5
    assert row["verdict"] == "stable" and f"saturated {at_limit:.3f} s" in row["verdict_reasons"]
