"""The controller runtime in the singular band: while sigma_min(J) < singular_threshold it warns
(throttled: one line per second of the steady clock, the rest counted) with sigma_min and m(q)
as the core computed them; when the arm is out of the band again one info line says so with
the new sigma_min; outside the band, or with the threshold 0 (the default), nothing is said.
singular_threshold, null_speed_limit and null_ramp_time changed at runtime reach the core
controller at the next tick."""

import numpy as np

from runtime_closed_loop import Logger, make_runtime
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.objectives.manipulability import manipulability

STRETCHED = np.array([0.1, -0.2, -0.12])
BENT = np.array([1.4265, -2.199, -1.1685])
DQ = np.zeros(3)


class Clock:
    now = 0.0

    def __call__(self):
        return self.now


def tick(runtime, q, k):
    result = runtime.loop.tick(q, DQ, runtime.zero_m, k * 4_000_000)
    runtime.report(result, k * 4_000_000, runtime._perf(), None)
    return result


def test_band_warning_throttled_with_sigma_and_m_then_out_again():
    arm = load_arm_model()
    logger = Logger()
    runtime = make_runtime(arm, logger, singular_threshold=0.2)
    clock = Clock()
    runtime.log._clock = clock
    sigma = np.linalg.svd(jacobian(arm, STRETCHED), compute_uv=False).min()
    for k in range(10):
        clock.now = 0.01 * k
        result = tick(runtime, STRETCHED, k)
    warnings = [t for lv, t in logger.lines if lv == "warn"]
    assert len(warnings) == 1
    assert f"sigma_min(J) = {sigma:.4g}" in warnings[0]
    assert f"m(q) = {manipulability(jacobian(arm, STRETCHED)):.4g}" in warnings[0]
    assert "singular_threshold 0.2" in warnings[0]
    assert result.out.damping > 0.0
    clock.now = 1.5
    tick(runtime, STRETCHED, 10)
    assert "(9 more like this" in logger.lines[-1][1]
    tick(runtime, BENT, 11)
    assert logger.lines[-1][0] == "info" and "out of the singular band again" in logger.lines[-1][1]
    count = len(logger.lines)
    for k in range(12, 20):
        tick(runtime, BENT, k)
    assert len(logger.lines) == count


def test_off_by_default_and_runtime_changes_reach_the_core():
    arm = load_arm_model()
    logger = Logger()
    runtime = make_runtime(arm, logger)
    assert tick(runtime, STRETCHED, 0).out.sigma_min is None
    assert not [t for lv, t in logger.lines if "singular" in t]
    runtime.staging.stage({"singular_threshold": 0.2, "null_speed_limit": 1.5,
                           "null_ramp_time": 0.8})
    runtime.apply_staged()
    controller = runtime.controller
    assert (controller.singular_threshold, controller.null_speed_limit,
            controller.null_ramp_time) == (0.2, 1.5, 0.8)
    assert tick(runtime, STRETCHED, 1).out.damping > 0.0
