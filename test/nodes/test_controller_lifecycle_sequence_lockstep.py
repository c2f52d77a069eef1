"""The managed controller against the lockstep simulator (autostart:=false), driven through
configure -> activate -> deactivate -> activate -> shutdown: no command before the activation
(the simulator waits at t = 0); the first command after each activation is the torque of holding
the arm where it is (computed here by the core from the simulator's state at that tick, within
1 N m); after the deactivation only the safe command (zero_torque: zeros) for stop_ramp_time of
sim time (ceil(0.1 s / 4 ms) = 25 ticks), then none (the simulator waits at the next tick); the
shutdown ends the process with code 0 and nothing more is commanded.  ~/status shows each state."""

import re
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from conftest import wait_until
from lifecycle_client import change_state, lifecycle_state
from rclpy_peer import RosPeer
from test_controller_harness import LATCHED, expected_controller, hold_torque
from ddarm_idic.contract import topics as T
from ddarm_idic.ros.qos import RECORD_QOS

CTL = "idic_controller"
PERIOD_NS = 4_000_000
RAMP_TICKS = 25  # stop_ramp_time 0.1 s (config/ddarm_idic.yaml) at 250 Hz
#: the simulated setup's controller inputs (bringup's): the simulator's control-rate copies
STOPPED = re.compile(r"stopped: (\d+) safe command\(s\) over 0\.1 s")
REMAPS = [arg for old, new in T.CONTROLLER_REMAPPINGS for arg in ("-r", f"{old}:={new}")]


class Run:
    """What the test process sees: the simulator's tick states, the controller's commands
    (its stamped record /idic/command) and its ~/status."""

    def __init__(self, peer):
        self.lock = threading.Lock()
        self.states = {}  # stamp ns -> (q, dq)
        self.commands = []  # (stamp ns, effort)
        self.lifecycles = []  # the 'lifecycle' value of each status
        node = peer.node
        node.create_subscription(JointState, T.DRIVER_RATE_STATES.name, self._state,
                                 QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        node.create_subscription(JointState, "/idic/command", self._command, RECORD_QOS)
        node.create_subscription(DiagnosticStatus, f"/{CTL}/status", self._status, LATCHED)

    def _state(self, msg):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        with self.lock:
            self.states[stamp] = (np.array(msg.position), np.array(msg.velocity))

    def _command(self, msg):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        with self.lock:
            self.commands.append((stamp, np.array(msg.effort)))

    def _status(self, msg):
        with self.lock:
            self.lifecycles.append({kv.key: kv.value for kv in msg.values}.get("lifecycle"))

    def newest_state(self):
        with self.lock:
            return max(self.states, default=None)

    def count(self):
        with self.lock:
            return len(self.commands)

    def zeros(self, since):
        """How many commands from index ``since`` on were exactly zero (zero_torque)."""
        with self.lock:
            return sum(1 for _, c in self.commands[since:] if not c.any())


def hold_error(run, core, index):
    """max |command - hold torque| of command ``index`` (N m), at the simulator's state then."""
    stamp, command = run.commands[index]
    q, dq = run.states[stamp]
    return float(np.max(np.abs(command - hold_torque(core, q, dq, hold_at=q)))), stamp


def test_lifecycle_sequence_against_the_lockstep_simulator(nodes, ros_env):
    core = expected_controller()
    nodes.start("simulator")
    nodes.start("trajectory")
    ctl = nodes.start(CTL, "-p", "autostart:=false", *REMAPS)
    log = lambda: nodes.log_text(ctl)  # noqa: E731
    with RosPeer(ros_env) as peer:
        run = Run(peer)
        assert wait_until(lambda: lifecycle_state(peer, CTL) == "unconfigured", 90.0), log()
        assert change_state(peer, CTL, "configure"), log()
        assert lifecycle_state(peer, CTL) == "inactive"
        assert wait_until(lambda: run.lifecycles and run.lifecycles[-1] == "inactive", 30.0)

        # inactive: nothing commanded, the simulator waits at its first tick
        assert wait_until(lambda: run.newest_state() is not None, 60.0), "no simulator state"
        time.sleep(1.0)  # the window of a negative check
        assert run.count() == 0 and run.newest_state() == 0, (run.commands[:3], log())

        # activate: the hold of the arm where it is, then the circle (the reference came meanwhile)
        assert change_state(peer, CTL, "activate"), log()
        assert lifecycle_state(peer, CTL) == "active"
        assert wait_until(lambda: run.count() > 0, 30.0), log()
        error, stamp = hold_error(run, core, 0)
        assert stamp == 0 and error <= 1.0, (error, run.commands[0])
        assert wait_until(lambda: run.newest_state() >= 2_000_000_000, 120.0), log()

        # deactivate while the arm moves along the circle: the safe command, then none
        moving = run.count()
        assert change_state(peer, CTL, "deactivate"), log()
        assert lifecycle_state(peer, CTL) == "inactive"
        # the node's own line when the stop is over, then every command it published before
        assert wait_until(lambda: STOPPED.search(log()), 60.0), log()
        sent = int(STOPPED.search(log()).group(1))
        assert wait_until(lambda: run.zeros(moving) == sent, 30.0), (run.zeros(moving), sent)
        time.sleep(1.0)  # the window of a negative check: nothing after the stop
        with run.lock:
            after = list(run.commands)
        assert sent == RAMP_TICKS and run.zeros(moving) == sent
        # (those received before the request was sent were published before it: not counted)
        first_safe = next(i for i, (_, c) in enumerate(after) if i >= moving and not c.any())
        safe = after[first_safe:]
        assert all(not c.any() for _, c in safe), "a computed command after the deactivation"
        assert [s for s, _ in safe] == [safe[0][0] + k * PERIOD_NS for k in range(RAMP_TICKS)]
        assert after[first_safe - 1][1].any()  # the circle was being commanded before
        stopped_at = safe[-1][0] + PERIOD_NS  # the tick the simulator waits at: no command
        assert run.newest_state() == stopped_at, (run.newest_state(), stopped_at)

        # activate again: the hold where the arm coasted to (the circle is forgotten)
        count = run.count()
        assert change_state(peer, CTL, "activate"), log()
        assert wait_until(lambda: run.count() > count + 10, 30.0), log()
        error, stamp = hold_error(run, core, count)
        assert stamp == stopped_at and error <= 1.0, (error, run.commands[count])
        assert np.linalg.norm(run.states[stamp][1]) > 0.1  # it coasted: the hold damps a motion
        assert run.lifecycles[-1] == "active"

        # shutdown (from active): finalized, the process ends, no command after it
        assert change_state(peer, CTL, "shutdown"), log()
        assert ctl.wait(timeout=60.0) == 0, log()
        count = run.count()
        time.sleep(0.5)
        assert run.count() == count
        assert wait_until(lambda: run.lifecycles[-1] == "finalized", 10.0), run.lifecycles[-3:]
    assert "shut down: finalized" in log()
    assert "Traceback" not in log()
