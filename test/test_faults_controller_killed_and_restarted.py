"""The controller killed (SIGKILL) mid-run: the lockstep simulator holds sim time (on_lockstep_timeout
wait), keeps re-publishing the tick (/clock at the same stamp) and warns; a new controller started
takes the re-published tick and sim time advances again."""

import signal
import time

from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer


def test_simulator_waits_then_resumes_with_a_new_controller(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "lockstep_timeout:=0.5")
    ctl = nodes.start("idic_controller", log_name="controller_1")
    with RosPeer(ros_env) as peer:
        clocks, commands = [], []
        peer.node.create_subscription(
            Clock, "/clock", lambda m: clocks.append((time.monotonic(), m.clock.sec * 10**9 + m.clock.nanosec)), 100)
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands", lambda m: commands.append(time.monotonic()), 100)
        assert wait_until(lambda: len(commands) > 50, timeout=60.0), nodes.log_text(ctl)

        nodes.stop(ctl, sig=signal.SIGKILL)
        killed = time.monotonic()
        time.sleep(2.0)
        held = [ns for t, ns in clocks if t > killed + 0.3]  # in-flight ticks done
        assert len(held) >= 10, held  # re-published every 0.1 s of wall time
        assert len(set(held)) == 1, sorted(set(held))  # sim time frozen
        assert wait_until(lambda: "sim time frozen at" in nodes.log_text(sim), 5.0), nodes.log_text(sim)
        frozen = held[-1]

        restarted = time.monotonic()
        ctl2 = nodes.start("idic_controller", log_name="controller_2")
        assert wait_until(lambda: max(ns for _, ns in clocks) > frozen + 40 * 4_000_000, timeout=60.0), \
            nodes.log_text(ctl2)
        advanced = [ns for t, ns in clocks if t > restarted]
        assert min(advanced) >= frozen  # continued from the held tick, no jump back
    assert sim.poll() is None and ctl2.poll() is None
    assert "Traceback" not in nodes.log_text(sim) + nodes.log_text(ctl2)
