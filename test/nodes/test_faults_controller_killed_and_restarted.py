"""The controller killed (SIGKILL) mid-run: the lockstep simulator holds sim time (on_lockstep_timeout
wait), keeps re-publishing the tick (/clock at the same stamp) and warns; a new controller started
takes the re-published tick and sim time advances again.

No wall-clock bound on when the re-publications arrive after the kill: the dead controller's
reliable readers stall the simulator's publishing (Fast DDS, seconds: 3 s measured in a loaded run
for the in-flight period's steps) and a sample lost on the way is repaired only at the writer's next
heartbeat, so the test synchronises on the simulator's own warning and on the messages themselves."""

import re
import signal

from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from conftest import wait_until
from rclpy_peer import RosPeer

FROZEN = re.compile(r"sim time frozen at (\d+\.\d+) s")
TICK_NS = 4_000_000


def test_simulator_waits_then_resumes_with_a_new_controller(nodes, ros_env):
    sim = nodes.start("simulator", "-p", "lockstep_timeout:=0.5")
    ctl = nodes.start("idic_controller", log_name="controller_1")
    with RosPeer(ros_env) as peer:
        clocks, commands = [], []
        peer.node.create_subscription(
            Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 100)
        peer.node.create_subscription(
            Float64MultiArray, "/effort_controller/commands", lambda m: commands.append(1), 100)
        assert wait_until(lambda: len(commands) > 50, timeout=60.0), nodes.log_text(ctl)

        warned = len(FROZEN.findall(nodes.log_text(sim)))  # the wait for the first command
        nodes.stop(ctl, sig=signal.SIGKILL)
        # the simulator's own report (after lockstep_timeout, at most one per 5 s)
        assert wait_until(lambda: len(FROZEN.findall(nodes.log_text(sim))) > warned, 30.0), nodes.log_text(sim)
        frozen = round(float(FROZEN.findall(nodes.log_text(sim))[warned]) * 1e9 / TICK_NS) * TICK_NS
        assert frozen > 0
        # re-published every 0.1 s: ten of them at the frozen stamp, and nothing after it
        assert wait_until(lambda: clocks.count(frozen) >= 10, 30.0), sorted(set(clocks))[-5:]
        held = clocks[clocks.index(frozen):]
        assert set(held) == {frozen}, sorted(set(held))  # sim time frozen
        seen = len(clocks)

        ctl2 = nodes.start("idic_controller", log_name="controller_2")
        assert wait_until(lambda: max(clocks) > frozen + 40 * TICK_NS, timeout=60.0), nodes.log_text(ctl2)
        advanced = clocks[seen:]
        assert min(advanced) >= frozen  # continued from the held tick, no jump back
    assert sim.poll() is None and ctl2.poll() is None
    assert "Traceback" not in nodes.log_text(sim) + nodes.log_text(ctl2)
