"""The verdicts find what is known of the paper's scenario at K_e = 200 kN/m: the paper's
gains (eq. 30) are stable; a driver that applies each command one period late (4 ms, a
250 Hz driver) makes the contact chatter (the arm bounces on the wall); two periods late the
torque swings over the actuator's range: unstable."""

import pytest

from conftest import CONFIG
from ddarm_idic.analysis.sweep import load_base, run_point

DURATION = 3.4  # s: the whole contact (2.67-3.26 s)


@pytest.fixture(scope="module")
def base():
    return load_base(CONFIG, duration=DURATION)


@pytest.mark.parametrize("point, verdict, why", [
    ({}, "stable", ""),
    ({"command_delay": 0.004}, "chatters", "contact lost"),
    ({"command_delay": 0.008}, "unstable", "torque oscillation"),
])
def test_verdict(base, point, verdict, why):
    row = run_point(base, point)
    assert row["verdict"] == verdict, row["verdict_reasons"]
    assert why in row["verdict_reasons"]
