"""Lockstep is a pure function of sim time: the same run (simulator, controller, trajectory, into
contact with a near wall) once undisturbed and once with the simulator and the controller frozen
(SIGSTOP ... SIGCONT) for seconds at random ticks gives a bit-identical command stream, compared
tick by tick by the stamps of /idic/command.  No wall-clock watchdog, timeout or re-send may change
which torque is applied at which step (before this was so, a frozen controller came back to a
stale-state zero command that the waiting simulator took for its tick, and a tick whose wrench
came late after 50 ms got f = 0)."""

import os
import random
import signal
import threading
import time

import numpy as np
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory

from conftest import wait_until
from rclpy_peer import RosPeer

DURATION = 2.2  # s of sim time: the path starts at 0.1 s and meets the wall at x = 0.25 m ~1.75 s
PERIOD_NS = 4_000_000
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def run(nodes, ros_env, tag, freezes=0, seed=0):
    """One lockstep run; {tick stamp ns: command} and the contact seen."""
    with RosPeer(ros_env, name=f"observer_{tag}") as peer:
        commands, references = {}, []
        peer.node.create_subscription(
            JointState, "/idic/command",
            lambda m: commands.setdefault(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, list(m.effort)), QOS)
        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", references.append, LATCHED)
        # The reference must be in the controller before the simulator's first state: which of
        # the two reaches a new controller first is a race of discovery, not of sim time.  So the
        # trajectory node gets its first /clock (t = 0: the path starts at 0.1 s) from here, the
        # controller is started and has the reference, and only then the simulator.
        traj = nodes.start("trajectory", "-p", "start_delay:=0.1", log_name=f"trajectory_{tag}")
        clock = peer.node.create_publisher(Clock, "/clock", 10)
        assert wait_until(lambda: clock.get_subscription_count() >= 2, 60.0)  # time source + first clock
        clock.publish(Clock())
        assert wait_until(lambda: references, 60.0), "no reference"
        ctl = nodes.start("idic_controller", log_name=f"controller_{tag}")
        assert wait_until(lambda: "reference: 1501 points" in nodes.log_text(ctl), 60.0), nodes.log_text(ctl)
        peer.node.destroy_publisher(clock)
        sim = nodes.start("simulator", "-p", f"duration:={DURATION}", "-p", "wall_position:=0.25",
                          log_name=f"simulator_{tag}")
        frozen = []
        if freezes:
            rng = random.Random(seed)

            # at random ticks of the run (not wall-clock moments: on a fast machine the run was
            # over before the second freeze), for a random wall-clock while
            ticks = int(DURATION * 1e9) // PERIOD_NS
            points = sorted(rng.sample(range(25, ticks - 60), freezes))

            def freezer():
                for point in points:
                    wait_until(lambda: len(commands) >= point or sim.poll() is not None, 300.0)
                    if sim.poll() is not None:
                        return
                    targets = rng.choice([[sim], [ctl], [sim, ctl]])
                    for proc in targets:
                        os.killpg(proc.pid, signal.SIGSTOP)
                    hold = rng.uniform(1.0, 2.0)
                    frozen.append(([p.args[0].rsplit("/", 1)[-1] for p in targets], round(hold, 2)))
                    time.sleep(hold)
                    for proc in targets:
                        os.killpg(proc.pid, signal.SIGCONT)

            thread = threading.Thread(target=freezer, daemon=True)
            thread.start()
        assert wait_until(lambda: sim.poll() is not None, 300.0), nodes.log_text(sim)
        if freezes:
            thread.join(timeout=10.0)
        assert sim.returncode == 0, nodes.log_text(sim)
        last = int(round(DURATION * 1e9)) // PERIOD_NS * PERIOD_NS
        wait_until(lambda: last - PERIOD_NS in commands, 10.0)
        summary = [line for line in nodes.log_text(sim).splitlines() if "summary" in line][-1]
        for proc in (ctl, traj):
            nodes.stop(proc)
    return commands, summary, frozen


def test_frozen_processes_do_not_change_the_command_stream(nodes, ros_env):
    calm, calm_summary, _ = run(nodes, ros_env, "calm")
    stormy, stormy_summary, frozen = run(nodes, ros_env, "frozen", freezes=3, seed=int(time.time()))
    assert len(frozen) >= 2, frozen  # the freezes really happened, during the run
    # both runs into contact (forces matter, so the wrench wait does) and with every tick from
    # the first one both observers saw (the first few may be published before the observer's
    # reader matched the new controller; the freezes only start after 20 commands were seen)
    assert "first_contact_time_s=inf" not in calm_summary, calm_summary
    grid = range(0, int(round(DURATION * 1e9)) + 1, PERIOD_NS)  # the last one: the simulator's final state
    start = min(t for t in grid if t in calm and t in stormy)
    assert start <= 200 * PERIOD_NS, start
    expected = {t for t in grid[:-1] if t >= start}
    assert expected <= set(calm) and expected <= set(stormy), (len(calm), len(stormy))
    assert set(calm) <= set(grid) and set(stormy) <= set(grid)  # no tick off the 4 ms grid
    different = [t for t in sorted(expected) if calm[t] != stormy[t]]  # bit for bit
    assert not different, (frozen, different[:5], [(calm[t], stormy[t]) for t in different[:3]])
    assert np.abs(np.array([calm[t] for t in sorted(expected)])).max() > 1.0
