"""~/target_pose through the nodes, the Panda's pose task (config/panda.yaml): a 0.2 m step of
the target with the hand's orientation held (simulator and controller in lockstep).  The
reference the controller tracked (p(q) + e, R_d = exp(e_o) R(q)) stays within the translation
limits (peak speed and acceleration within 1 %, and reaching them) and does not turn, no two
consecutive commands differ by more than 10 N m, and the hand settles within 0.1 mm and 1 mrad
of the target."""

import numpy as np
import pinocchio as pin

from drive_harness import drive

START = np.array([0.45, 0.0, 0.6])  # panda.yaml: initial_ee_position, the hand pointing down
DOWN = (1.0, 0.0, 0.0, 0.0)  # x, y, z, w: pi about x
TARGET = START + (0.0, 0.2, 0.0)
VELOCITY, ACCELERATION = 0.25, 1.0  # the default target_max_velocity / _acceleration


def test_step_within_the_limits_and_settled(nodes, ros_env):
    run = drive(nodes, ros_env, 2.2, panda=True, before=lambda c: c.pose(TARGET, DOWN))
    assert "source: target_pose drives from 0.000000 s" in run.logs
    speed, acceleration = run.reference_speed(), run.reference_acceleration()
    turn_rate, _ = run.rotation_rates()
    R_target = np.diag([1.0, -1.0, -1.0])
    settled = run.at(1.7)
    position = np.linalg.norm(run.p[settled:] - TARGET, axis=1).max()
    orientation = max(np.linalg.norm(pin.log3(R_target @ R.T)) for R in run.R[settled:])
    print(f"peak reference speed {speed.max():.5f} m/s, acceleration {acceleration.max():.5f} "
          f"m/s^2, turn rate {turn_rate.max():.2e} rad/s, largest command step "
          f"{run.largest_command_step():.3f} N m, settled within {position * 1e3:.5f} mm and "
          f"{orientation * 1e3:.5f} mrad")
    assert VELOCITY * 0.99 < speed.max() <= VELOCITY * 1.01
    assert ACCELERATION * 0.95 < acceleration.max() <= ACCELERATION * 1.01
    assert turn_rate.max() < 1e-6
    np.testing.assert_allclose(run.x_d[-1], TARGET, rtol=0, atol=1e-9)
    assert run.largest_command_step() <= 10.0
    assert position < 1e-4 and orientation < 1e-3
