"""The lockstep simulator killed (SIGKILL, a crash) mid-run under the real controller: sim time
stops with it, so the controller commands nothing (no wall-clock watchdog acts in lockstep), it
warns that the arm waits with the simulator; a new simulator (its stamps start again at 0) starts
a new tick sequence and control resumes with non-zero, finite torques within the limits."""

import signal
import time

import numpy as np
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

LIMITS = np.array([200.0, 100.0, 40.0])


def test_controller_waits_with_the_simulator_then_resumes(nodes, ros_env):
    sim = nodes.start("simulator", log_name="simulator_1")
    nodes.start("trajectory")  # a moving reference: the torques are clearly non-zero
    ctl = nodes.start("idic_controller")
    with RosPeer(ros_env) as peer:
        commands = []  # (wall time, torques)
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands",
            lambda m: commands.append((time.monotonic(), list(m.data))), 100)
        assert wait_until(lambda: np.abs(commands[-1][1]).max() > 1.0 if commands else False,
                          timeout=60.0), nodes.log_text(ctl)

        nodes.stop(sim, sig=signal.SIGKILL)
        killed = time.monotonic()
        # sim time stopped: nothing is commanded; the controller says the arm waits
        assert wait_until(lambda: "on sim time the arm waits with the simulator" in nodes.log_text(ctl), 10.0)
        stopped = len(commands)
        time.sleep(1.0)  # a window in which a wall-clock watchdog would have acted (it must not)
        assert len(commands) == stopped, commands[stopped:]
        assert "commanding the safe command" not in nodes.log_text(ctl)

        sim2 = nodes.start("simulator", log_name="simulator_2")
        # the new simulator's stamps restart at 0: a new tick sequence (the path's start time,
        # 0.5 s on the old clock, is ahead again: the arm holds, then follows the path)
        assert wait_until(lambda: "restarting the tick sequence" in nodes.log_text(ctl), 30.0), nodes.log_text(ctl)
        assert wait_until(lambda: np.abs(commands[-1][1]).max() > 1.0 and len(commands) > stopped + 50,
                          timeout=60.0), nodes.log_text(ctl)
        assert all(t > killed for t, _ in commands[stopped:])
    tau = np.array([c for _, c in commands])
    assert np.isfinite(tau).all() and (np.abs(tau) <= LIMITS + 1e-9).all()
    assert sim2.poll() is None and ctl.poll() is None
    assert "Traceback" not in nodes.log_text(ctl)
