"""The simulator killed (SIGKILL, a crash) mid-run under the real controller: after state_timeout
the controller commands zero torque and says so; a new simulator started (its stamps start again
at 0) is taken up and control resumes with non-zero, finite torques within the limits."""

import signal
import time

import numpy as np
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

LIMITS = np.array([200.0, 100.0, 40.0])


def test_controller_goes_safe_then_resumes(nodes, ros_env):
    sim = nodes.start("simulator", log_name="simulator_1")
    nodes.start("trajectory")  # a moving reference: the torques are clearly non-zero
    ctl = nodes.start("idic_controller", "-p", "state_timeout:=0.2")
    with RosPeer(ros_env) as peer:
        commands = []  # (wall time, torques)
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands",
            lambda m: commands.append((time.monotonic(), list(m.data))), 100)
        assert wait_until(lambda: np.abs(commands[-1][1]).max() > 1.0 if commands else False,
                          timeout=60.0), nodes.log_text(ctl)

        nodes.stop(sim, sig=signal.SIGKILL)
        killed = time.monotonic()
        assert wait_until(lambda: commands[-1][1] == [0.0, 0.0, 0.0], timeout=5.0), commands[-3:]
        t_zero = next(t for t, c in commands if t > killed and c == [0.0, 0.0, 0.0])
        assert t_zero - killed < 0.2 + 1.0  # state_timeout + the checks + delivery
        assert wait_until(lambda: "commanding zero torque" in nodes.log_text(ctl), 5.0)
        time.sleep(1.5)
        stale = [c for t, c in commands if t > t_zero]
        assert stale and all(c == [0.0, 0.0, 0.0] for c in stale)  # only the safe command while stale

        resumed_from = len(commands)
        sim2 = nodes.start("simulator", log_name="simulator_2")
        # commanding again: the new simulator's states are taken (its stamps restart at 0, the
        # path's start time is 0.5 s on the old clock: the arm holds, then follows the path)
        assert wait_until(lambda: "control resumed" in nodes.log_text(ctl), 30.0), nodes.log_text(ctl)
        assert wait_until(lambda: np.abs(commands[-1][1]).max() > 1.0, timeout=60.0), nodes.log_text(ctl)
        assert len(commands) > resumed_from + 50
    tau = np.array([c for _, c in commands])
    assert np.isfinite(tau).all() and (np.abs(tau) <= LIMITS + 1e-9).all()
    assert sim2.poll() is None and ctl.poll() is None
    assert "Traceback" not in nodes.log_text(ctl)
