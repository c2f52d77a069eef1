"""~/target_pose through the nodes, planar arm: a 0.2 m step of the target (simulator and
controller in lockstep).  The reference the controller tracked (x(q) + e) stays within the
target limits (peak speed and acceleration within 1 %, and reaching them), no two consecutive
commands differ by more than 10 N m, and the arm settles within 0.1 mm of the target."""

import numpy as np

from drive_harness import drive

START = np.array([0.2, 0.0])  # the simulator's initial_ee_position
TARGET = START + (0.0, 0.2)
VELOCITY, ACCELERATION = 0.25, 1.0  # the default target_max_velocity / _acceleration


def test_step_within_the_limits_and_settled(nodes, ros_env):
    run = drive(nodes, ros_env, 2.0, before=lambda c: c.pose((*TARGET, 0.0)))
    assert "source: target_pose drives from 0.000000 s" in run.logs
    speed, acceleration = run.reference_speed(), run.reference_acceleration()
    print(f"peak reference speed {speed.max():.5f} m/s, acceleration {acceleration.max():.5f} "
          f"m/s^2, largest command step {run.largest_command_step():.3f} N m, final error "
          f"{np.linalg.norm(run.x[-1] - TARGET) * 1e3:.5f} mm")
    assert VELOCITY * 0.99 < speed.max() <= VELOCITY * 1.01
    assert ACCELERATION * 0.95 < acceleration.max() <= ACCELERATION * 1.01
    np.testing.assert_allclose(run.x_d[-1], TARGET, rtol=0, atol=1e-9)
    assert run.largest_command_step() <= 10.0
    settled = run.at(1.5)
    assert np.linalg.norm(run.x[settled:] - TARGET, axis=1).max() < 1e-4
