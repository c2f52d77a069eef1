"""~/target_pose streamed at 50 Hz through the nodes (planar arm, lockstep): a circle of targets
(radius 0.1 m, one turn in 4 s, sent on sim time from the tick states) is followed: every target
a new plan from the reference state, the reference goes round the circle, and the end-effector
stays within 0.2 mm of the reference the controller generated (the published error e = x_d - x),
no two consecutive commands more than 10 N m apart."""

import numpy as np

from drive_harness import drive

CENTRE, RADIUS, TURN_S = np.array([0.3, 0.0]), 0.1, 4.0  # starts at the arm: (0.2, 0)
EVERY_NS = 20_000_000  # 50 Hz


def circle(t):
    angle = np.pi + 2 * np.pi * t / TURN_S
    return CENTRE + RADIUS * np.array([np.cos(angle), np.sin(angle)])


def stream(client, t_ns):
    if t_ns % EVERY_NS == 0 and t_ns <= TURN_S * 1e9:
        client.pose((*circle(t_ns * 1e-9), 0.0))


def test_circle_stream_is_tracked(nodes, ros_env):
    run = drive(nodes, ros_env, TURN_S + 0.6, script=stream)
    error = np.linalg.norm(run.e[:, :2], axis=1)
    radius = np.linalg.norm(run.x_d - CENTRE, axis=1)
    moving = (run.t > 0.5) & (run.t < TURN_S)
    print(f"largest |x_d - x| {error.max() * 1e3:.4f} mm, reference radius "
          f"{radius[moving].min():.4f}..{radius[moving].max():.4f} m, peak reference speed "
          f"{run.reference_speed().max():.4f} m/s, largest command step "
          f"{run.largest_command_step():.3f} N m")
    assert error.max() < 2e-4
    assert run.largest_command_step() <= 10.0
    assert np.abs(radius[moving] - RADIUS).max() < 0.005  # round the circle, a few mm behind
    swept = np.unwrap(np.arctan2(*(run.x_d - CENTRE)[:, ::-1].T))
    assert swept[-1] - swept[0] > 2 * np.pi - 0.01  # a whole turn
    np.testing.assert_allclose(run.x_d[-1], circle(TURN_S), rtol=0, atol=1e-9)  # the last one
