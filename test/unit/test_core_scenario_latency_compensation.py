"""Latency compensation in the ROS-free run, as the node's realtime mode on sim time: the
controller sees the state predicted to t + h (h = min(command_delay, one period)) by the
runtime's StatePredictor under the previous command, and the reference at t + h.  One period
of delay triples the free-motion error (0.013 -> 0.041 mm); compensating brings it back
within 10 % of the undelayed run.  Without a predictor the run is refused."""

import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.runtime.latency import StatePredictor

ARM = load_arm_model()
DURATION = 1.5  # s: the free motion's largest error is before 1.5 s


def max_error(**driver):
    config = ScenarioConfig(duration=DURATION, **driver)
    return run_scenario(ARM, config, predictor=StatePredictor(ARM)).error.max()


def test_compensation_recovers_the_tracking_of_a_period_late_driver():
    undelayed = max_error()
    late = max_error(command_delay=0.004)
    compensated = max_error(command_delay=0.004, latency_compensation=True)
    assert late > 2.5 * undelayed
    assert abs(compensated - undelayed) < 0.1 * undelayed


def test_horizon_is_the_delay_capped_at_one_period():
    assert ScenarioConfig(command_delay=0.002, latency_compensation=True).horizon == 0.002
    assert ScenarioConfig(command_delay=0.006, latency_compensation=True).horizon == 0.004
    assert ScenarioConfig(command_delay=0.006, latency_compensation=False).horizon == 0.0


def test_prediction_needs_a_predictor():
    config = ScenarioConfig(duration=0.01, command_delay=0.004, latency_compensation=True)
    with pytest.raises(ValueError, match="predictor"):
        run_scenario(ARM, config)
