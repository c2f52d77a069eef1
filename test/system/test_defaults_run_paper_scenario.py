"""`ros2 run` of simulator, trajectory and idic_controller with no parameter file runs the paper's
loop: the path is stamped on the simulator's clock (sim time, not wall time), the controller ticks
on the simulator's states, and the end-effector follows the circle.

Started one after the other as a user would in three terminals (trajectory, simulator,
controller), with nothing but their declared defaults.
"""

import math
import re
import threading

from conftest import wait_until
from geometry_msgs.msg import Vector3Stamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy_peer import RosPeer
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

NS = 1_000_000_000
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# the controller's /idic/* outputs keep their last 1000 ticks for a late reader (TRANSIENT_LOCAL):
# a peer matched late on a loaded machine still gets the ticks from the first one
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
MOVING_S = 2.0  # s of the path to follow (the wall is first touched ~2.7 s into the path)
FREE_S = 2.6  # s into the path before which the arm moves freely
SETTLE_S = 0.3  # s after the end of a join before the tracking bound applies
# Ticks are counted from here on (the peer's subscription may match the controller's publisher
# after its first ticks: the transient-local history brings those, up to 1000 of them).
COUNTED_FROM_S = 1.0
#: free motion the tracking bound is checked over: at least this many ticks (0.5 s at 250 Hz)
MIN_TRACKED_TICKS = 125
PATH_S = 6.0  # the default path's duration (one turn, back to its start point)


def stamp_ns(msg):
    return msg.header.stamp.sec * NS + msg.header.stamp.nanosec


def test_nodes_with_their_defaults_run_the_paper_scenario(nodes, ros_env):
    with RosPeer(ros_env) as peer:
        references, errors = [], []
        lock = threading.Lock()

        def on_error(msg):
            v = msg.vector
            with lock:
                errors.append((stamp_ns(msg), math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z)))

        peer.node.create_subscription(MultiDOFJointTrajectory, "/idic/reference", references.append, LATCHED)
        peer.node.create_subscription(Vector3Stamped, "/idic/task_error", on_error, RELIABLE)

        trajectory = nodes.start("trajectory", params_file=None)
        assert wait_until(lambda: "waiting for /clock" in nodes.log_text(trajectory), timeout=60.0), \
            nodes.log_text(trajectory)  # use_sim_time by default: no wall-time path
        simulator = nodes.start("simulator", params_file=None)
        assert wait_until(lambda: references, timeout=60.0), nodes.log_text(trajectory)
        path_start = stamp_ns(references[-1])
        # stamped from the paused simulator's t = 0: start_delay (0.5 s) of sim time
        assert path_start == NS // 2, path_start
        duration = references[-1].points[-1].time_from_start
        assert duration.sec == 6 and duration.nanosec == 0

        controller = nodes.start("idic_controller", params_file=None)
        # With its defaults the controller does not wait for the path (wait_for_reference is for
        # a lockstep bringup): whether its first ticks have the path depends on the order in which
        # discovery brings it the simulator's state and the reference (once the reference came
        # 2 s late).  A path that starts before the controller has it is joined from the arm,
        # never jumped to (logged); the circle is then followed from the end of the join.
        first_use = re.compile(r"reference (?:starts [\d.]+ s after the tick that took it|first used "
                               r"([\d.]+) s after its start time); the arm is ([\d.]+) mm .*?"
                               r"(?:tracked as is|joined from the arm over ([\d.]+) s)")
        assert wait_until(lambda: first_use.search(nodes.log_text(controller)), timeout=120.0), \
            nodes.log_text(controller)[-3000:]
        late, distance_mm, join = first_use.search(nodes.log_text(controller)).groups()
        joined_at = path_start + int(float(late or 0.0) * NS)
        # after a join the error settles with the impedance (0.28 mm at the join's end, 16 um
        # less per tick, in a colcon run): measured from SETTLE_S after it
        followed_from = joined_at + int((float(join) + SETTLE_S) * NS) if join else path_start
        target = path_start + int(MOVING_S * NS)
        if join:  # follow up to just before the wall (first touched ~2.7 s into the path)
            target = max(target, min(followed_from + int(MOVING_S * NS), path_start + int(FREE_S * NS)))
        def followed():
            with lock:
                return errors and errors[-1][0] >= target

        assert wait_until(followed, timeout=600.0, interval=0.2), (
            nodes.log_text(controller)[-3000:] + nodes.log_text(simulator)[-2000:])
        with lock:
            ticks = sorted(set(errors))
        moving = [e for t, e in ticks if followed_from <= t <= target]
        if len(moving) < MIN_TRACKED_TICKS:
            # a join that ends near the wall leaves too little free motion to measure: once the
            # turn is over (the arm back at the start point), the path is restarted; the
            # controller has it before it starts, so it is tracked from its start time
            end = path_start + int((PATH_S + SETTLE_S) * NS)
            assert wait_until(lambda: errors and errors[-1][0] >= end, timeout=600.0, interval=0.2)
            count = len(references)
            response = peer.call(Trigger, "/trajectory/start", Trigger.Request())
            assert response is not None and response.success, response
            assert wait_until(lambda: len(references) > count, timeout=60.0)
            restart = stamp_ns(references[-1])
            assert restart > end - int(SETTLE_S * NS), (restart, end)
            target = restart + int(MOVING_S * NS)
            assert wait_until(followed, timeout=600.0, interval=0.2), nodes.log_text(controller)[-3000:]
            with lock:
                ticks = sorted(set(errors))
            moving = [e for t, e in ticks if restart + int(COUNTED_FROM_S * NS) <= t <= target]
    for proc in (trajectory, simulator, controller):
        assert proc.poll() is None, nodes.log_text(proc)[-3000:]

    # the controller's ticks are the simulator's 250 Hz ticks on the sim-time line from 0
    stamps = [t for t, _ in ticks]
    assert all(t % (NS // 250) == 0 for t in stamps), stamps[:10]
    counted = [t for t in stamps if path_start + int(COUNTED_FROM_S * NS) <= t <= path_start + int(MOVING_S * NS)]
    assert len(counted) >= 0.95 * (MOVING_S - COUNTED_FROM_S) * 250, (len(counted), stamps[:3])
    if join:  # no jump: while joining, the target starts at the arm and approaches the path
        # over the join in free motion; a path first used after the free window (discovery
        # brought it that late) is joined toward the wall: its first 10 ticks then, before the
        # target, starting at the arm at rest, can reach it
        free_end = min(followed_from, path_start + int(FREE_S * NS))
        if free_end <= joined_at:
            free_end = joined_at + 10 * (NS // 250)
        joining = [e for t, e in ticks if joined_at <= t <= free_end]
        assert max(joining) < max(2e-3, 0.25 * float(distance_mm) * 1e-3), (max(joining), distance_mm)
    # the circle is tracked: the path moves 33 cm along the arc in this time, |e| stays below 0.1 mm
    # (the paper scenario's 0.013 mm; a controller holding still would be centimetres off)
    assert len(moving) >= MIN_TRACKED_TICKS, (len(moving), followed_from, target)
    assert max(moving) < 1e-4, max(moving)
