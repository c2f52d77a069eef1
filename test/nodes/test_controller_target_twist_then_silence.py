"""~/target_twist through the nodes (planar arm, lockstep): 0.2 m/s along y streamed at 50 Hz
for 1 s, then nothing.  The reference moves at the twist and comes to rest twist_timeout (0.1 s)
after the last twist it applied plus the deceleration limits' time (0.2/1 + 1/10 = 0.3 s:
acceleration 1 m/s^2, jerk 10 m/s^3 from 0.2 m/s), counted from the tick the timeout fired on.
The arm is at rest then: below 1 % of the twist's speed (2 mm/s) and within 0.1 mm of where the
reference stopped, from then on (the impedance's own settling, e ~ 0.1 mm, takes it below
1 mm/s a few ticks later)."""

import re

import numpy as np

from drive_harness import DT, drive

SPEED, EVERY_NS, FOR_NS = 0.2, 20_000_000, 1_000_000_000
STOP_S = SPEED / 1.0 + 1.0 / 10.0  # v / a + a / j (v > a^2 / j: the acceleration saturates)


def stream(client, t_ns):
    if t_ns % EVERY_NS == 0 and t_ns <= FOR_NS:
        client.twist((0.0, SPEED, 0.0))


def test_twist_then_silence_comes_to_rest_in_time(nodes, ros_env):
    run = drive(nodes, ros_env, 1.8, script=stream)
    match = re.search(r"no ~/target_twist since ([0-9.]+) s \(twist_timeout 0.1 s\): coming to "
                      r"rest from ([0-9.]+) s", run.logs)
    assert match, run.logs[-3000:]
    last, stopping = float(match.group(1)), float(match.group(2))
    # the last twist is the one sent at the 1.0 s tick, taken at the first tick after it
    # arrived (a loaded machine delivers it ticks later: the lockstep loop does not wait for a
    # client's input); the stop is timed from it
    assert 1.0 <= last < 1.5 and 0.1 < stopping - last <= 0.1 + DT + 1e-9
    bound = stopping + STOP_S + 1e-9
    speed = run.reference_speed()
    moving = (run.t[1:] > 0.5) & (run.t[1:] < last)
    arm = run.arm_speed()
    reference_rest = run.t[np.flatnonzero(speed > 0.0)[-1] + 1]
    after = run.t >= bound
    below_1 = run.t[np.flatnonzero(arm > 1e-3)[-1] + 1]
    drift = np.linalg.norm(run.x[after] - run.x_d[-1], axis=1).max()
    print(f"last twist {last:.3f} s, stopping from {stopping:.3f} s, reference at rest from "
          f"{reference_rest:.3f} s (bound {bound:.3f} s); from then on the arm below "
          f"{arm[after].max() * 1e3:.3f} mm/s and within {drift * 1e3:.4f} mm, below 1 mm/s from "
          f"{below_1:.3f} s; reference speed while moving {speed[moving].min():.6f}.."
          f"{speed[moving].max():.6f} m/s")
    np.testing.assert_allclose(speed[moving], SPEED, rtol=1e-6)
    assert reference_rest <= bound
    assert arm[after].max() < 0.01 * SPEED and drift < 1e-4
    assert "the streamed target is at rest from" in run.logs
    assert np.abs(run.x_d[:, 0] - run.x_d[0, 0]).max() < 1e-12  # x held: only y moved
