"""Real-time pair (simulator mode realtime, controller mode timer on sim time): the simulator, the
clock source, killed mid-run stops the controller's sim-time timer; its steady-clock watchdog
still commands zero torque about every 20 ms and says so, and no tick is computed. A new simulator
(sim time starting at 0 again: the clock jumps back) is followed: ticks resume (the per-tick
/idic/manipulability output flows again), commands finite and within the limits.

(At rest at the hold point the IDIC torque is exactly zero, so ticks, not non-zero torques, show
that control resumed.)"""

import signal
import time

import numpy as np
from std_msgs.msg import Float64, Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

LIMITS = np.array([200.0, 100.0, 40.0])


def test_timer_controller_goes_safe_and_follows_a_new_clock_source(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "mode:=timer", "-p", "state_timeout:=0.2")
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
        killed = time.monotonic()
        assert wait_until(lambda: commands[-1][1] == [0.0, 0.0, 0.0], timeout=5.0), commands[-3:]
        assert wait_until(lambda: "commanding zero torque" in nodes.log_text(ctl), 5.0)
        time.sleep(max(0.0, killed + 2.0 - time.monotonic()))
        window = [c for t, c in commands if killed + 1.0 < t <= killed + 2.0]
        assert len(window) >= 20, len(window)  # ~ every 20 ms while stale (50 in 1 s unloaded)
        assert all(c == [0.0, 0.0, 0.0] for c in window)
        assert not [t for t, _ in ticks if killed + 1.0 < t], "ticks computed without a clock source"

        restarted = time.monotonic()
        sim2 = nodes.start("simulator", "-p", "mode:=realtime", log_name="simulator_2")
        assert wait_until(lambda: "control resumed" in nodes.log_text(ctl), 60.0), nodes.log_text(ctl)
        assert wait_until(lambda: len([t for t, _ in ticks if t > restarted]) > 100, timeout=60.0), \
            nodes.log_text(ctl)
        assert all(np.isfinite(m) and m > 0.0 for t, m in ticks if t > restarted)
    tau = np.array([c for _, c in commands])
    assert np.isfinite(tau).all() and (np.abs(tau) <= LIMITS + 1e-9).all()
    assert sim2.poll() is None and ctl.poll() is None
    assert "Traceback" not in nodes.log_text(ctl)
