"""The documented real-arm setup (config/real_arm.yaml: mode realtime, use_sim_time false, the
model from robot_description, ft_sign on_sensor, the wrench remapped from
force_torque_sensor_broadcaster) against fake_arm_driver, a ros2_control-like 1 kHz hardware loop
on the wall clock with a gripper joint: the circle announced 1 s ahead is tracked before the wall
and pressed into it with the paper's force.

Bounds: the target numbers (<= 0.2 mm before contact, 30-55 N mean contact force) are measured by
bench/bench_real_arm.py (docs/real_arm.md: 0.007-0.12 mm, 41 N on this loaded machine); this test
bounds the error at 1 mm, which a loop made unstable by latency or a wrong sign, frame, time base
or joint mapping exceeds by far (they give centimetres or kN), while an idle machine's scheduling
stalls do not. A loaded one starves the 1 kHz loop (683 mm and a 419 ms latency p99 beside the
suite's other processes): a wall-clock figure, run by `make test-realtime`; the wiring it relies on
(sign, frame, model from robot_description, joint names) is checked event by event by the
test_fake_arm_* and test_controller_* tests of `make test`."""

import pytest

from realtime_runs import fifo_priorities, run_once


@pytest.mark.realtime
def test_fake_arm_tracks_the_circle_in_real_time(ros_env, tmp_path):
    figures = run_once(ros_env, tmp_path, "fake", lead=1.0, after_contact=0.5, fifo=fifo_priorities())
    info = {k: v for k, v in figures.items() if k != "driver_summary"}
    print(info)
    assert figures["exit_codes"] == [0, 0] and not figures["tracebacks"], info
    assert figures["first_contact_s"] is not None and 2.5 < figures["first_contact_s"] < 2.9, info
    assert figures["max_free_motion_error_mm"] < 1.0, info
    assert figures["max_free_motion_error_from_driver_states_mm"] < 1.0, info
    assert 30.0 <= figures["mean_contact_force_N"] <= 55.0, info
    assert figures["peak_contact_force_at_ticks_N"] < 300.0, info
    assert figures["latency_ms"] is not None and 0.0 < figures["latency_ms"]["median"] < 20.0, info
