"""Real-time simulator (mode realtime, on sim time) with the controller in timer mode on sim time:
the simulator, the clock source, killed mid-run stops sim time, and with it the controller's timer
and its sim-time watchdog: nothing is commanded and no tick computed (the arm is the simulator,
frozen), only a warning on the wall clock.  A new simulator (sim time starting at 0 again: the
clock jumps back) is followed: ticks resume, commands finite and within the limits.

(At rest at the hold point the IDIC torque is exactly zero, so ticks, not non-zero torques, show
that control resumed.)"""

import signal
import time

import numpy as np
from std_msgs.msg import Float64, Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

LIMITS = np.array([200.0, 100.0, 40.0])


def test_timer_controller_waits_on_sim_time_and_follows_a_new_clock_source(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "mode:=timer")
    sim = nodes.start("simulator", "-p", "mode:=realtime", log_name="simulator_1")
    with RosPeer(ros_env) as peer:
        commands, ticks = [], []
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands",
            lambda m: commands.append((time.monotonic(), list(m.data))), 100)
        peer.node.create_subscription(
            Float64, "/idic/manipulability", lambda m: ticks.append((time.monotonic(), m.data)), 100)
        assert wait_until(lambda: len(commands) > 100, timeout=60.0), nodes.log_text(ctl)
        nodes.stop(sim, sig=signal.SIGKILL)
        assert wait_until(lambda: "on sim time the arm waits with the simulator" in nodes.log_text(ctl), 10.0)
        stopped, ticked = len(commands), len(ticks)
        time.sleep(1.0)  # a window in which a wall-clock watchdog would have acted (it must not)
        assert len(commands) == stopped and len(ticks) == ticked
        assert "commanding the safe command" not in nodes.log_text(ctl)

        restarted = time.monotonic()
        sim2 = nodes.start("simulator", "-p", "mode:=realtime", log_name="simulator_2")
        assert wait_until(lambda: len([t for t, _ in ticks if t > restarted]) > 100, timeout=60.0), \
            nodes.log_text(ctl)
        assert all(np.isfinite(m) and m > 0.0 for t, m in ticks if t > restarted)
    tau = np.array([c for _, c in commands])
    assert np.isfinite(tau).all() and (np.abs(tau) <= LIMITS + 1e-9).all()
    assert sim2.poll() is None and ctl.poll() is None
    assert "Traceback" not in nodes.log_text(ctl)
