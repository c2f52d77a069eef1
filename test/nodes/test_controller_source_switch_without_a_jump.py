"""The newest source drives, and a switch joins from the current reference state (planar arm,
simulator and controller in lockstep): the paper's circle on /idic/reference, a ~/target_pose
while it moves, then a new /idic/reference while the stream moves (joined from the stream's
state, not from the arm).  ~/status says which source drives at each switch and the log has a
line for each; the reference the controller tracked (x(q) + e) never jumps: its speed and
acceleration stay within the join and target limits across the switches, no command step is
over 10 N m, and the arm tracks it within 0.2 mm throughout."""

import re

import numpy as np

from ddarm_idic.core.trajectory import CirclePath
from drive_harness import drive

MS = 1_000_000
CIRCLE = CirclePath()  # starts at the arm, (0.2, 0): 6 s round (0.45, 0), r 0.25


def script(client, t_ns):
    if t_ns == 1200 * MS:  # 1.2 s into the circle, moving at ~0.2 m/s
        client.pose((0.4, 0.2, 0.0))
    if t_ns == 1700 * MS:  # the stream still moving: the circle again, from 2.2 s
        client.reference(2200 * MS, CIRCLE, CIRCLE.duration)


def test_switches_are_reported_and_joined(nodes, ros_env):
    run = drive(nodes, ros_env, 3.2, script=script,
                before=lambda c: c.reference(0, CIRCLE, CIRCLE.duration),
                wait_log="reference: 1501 points")
    assert run.sources == ["reference", "target_pose", "reference"], run.sources
    assert "source: target_pose drives from 1.2" in run.logs
    # the new /idic/reference (1501 points) drives from the first tick after it arrived: sent at
    # the 1.7 s tick, it can arrive ticks later on a loaded machine (the lockstep loop does not
    # wait for a client's input); the join from the stream's state ends long before 3.1 s
    back = re.findall(r"source: reference drives from ([0-9.]+) s", run.logs)
    assert back and 1.7 <= float(back[-1]) < 2.4, back
    assert "joined from the reference state over" in run.logs
    speed, acceleration = run.reference_speed(), run.reference_acceleration()
    error = np.linalg.norm(run.e[:, :2], axis=1)
    switches = [run.at(1.2), run.at(float(back[-1]))]
    around = np.concatenate([np.arange(k - 5, k + 5) for k in switches])
    print(f"peak reference speed {speed.max():.4f} m/s, acceleration {acceleration.max():.4f} "
          f"m/s^2 (around the switches {speed[around].max():.4f} m/s, "
          f"{acceleration[around].max():.4f} m/s^2), largest command step "
          f"{run.largest_command_step():.3f} N m, largest |e| {error.max() * 1e3:.4f} mm")
    assert speed.max() <= 0.55 * 1.01 and acceleration.max() <= 3.0 * 1.01  # the join limits
    assert run.largest_command_step() <= 10.0
    assert error.max() < 2e-4
    k = run.at(3.1)  # the join has ended: on the circle again
    np.testing.assert_allclose(run.x_d[k], CIRCLE.sample(run.t[k] - 2.2)[0], atol=1e-6)
