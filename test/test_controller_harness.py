"""Test-process side of the idic_controller node tests (no tests here; imported by them).

:class:`FakeArm` is a tiny rclpy node on the test's own ROS_DOMAIN_ID that plays the
simulator: it publishes tick states (and wrenches, references) as the lockstep
protocol of docs/interfaces.md does, collects what the controller publishes, and
talks to the controller's standard parameter services; it follows the controller's latched
``~/status`` (:meth:`FakeArm.status`, :meth:`FakeArm.wait_for_status`).  :func:`expected_controller`
builds the core IdicController with the gains of config/ddarm_idic.yaml, so a test
computes the torque it expects independently of the node.
"""

from __future__ import annotations

import os
import time

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Transform, Twist, WrenchStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from conftest import CONFIG
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.model import load_arm_model

JOINTS = ["joint1", "joint2", "joint3"]
PERIOD_NS = 4_000_000  # 250 Hz
#: Controller arguments that switch reference joining off (a tick is then exactly the core's
#: torque for any reference, which the plumbing tests compare with).
NO_JOIN = ("-p", "join_position_tolerance:=1.0", "-p", "join_velocity_tolerance:=10.0")
#: A bent configuration near the paper's start (x ~ (0.2, 0)) and a nonzero velocity.
Q0 = np.array([1.4265, -2.1990, -1.1685])
DQ0 = np.array([0.3, -0.2, 0.5])

RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def controller_config() -> dict:
    return yaml.safe_load(CONFIG.read_text())["idic_controller"]["ros__parameters"]


def expected_controller(law=None, **overrides) -> IdicController:
    """The core controller with the YAML's gains and law (``law`` replaces the YAML's
    controller_law, ``overrides`` replace ImpedanceGains fields)."""
    cfg = controller_config()
    arm = load_arm_model(None, cfg["ee_frame"], cfg["task_axes"], cfg["gravity"])
    values = dict(
        alpha=cfg["alpha"],
        Bd=np.array(cfg["Bd"]).reshape(2, 2),
        Kd=np.array(cfg["Kd"]).reshape(2, 2),
        beta_N=cfg["beta_N"],
        kappa=cfg["kappa"],
    )
    values.update(overrides)
    return IdicController(
        arm, ImpedanceGains(**values), cfg["weighting"] or None,
        np.array(cfg["torque_limits"], dtype=float), law=law or cfg["controller_law"],
    )


def hold_torque(core: IdicController, q, dq, hold_at=Q0):
    """The core's torque before any reference: hold x(hold_at) at rest, null motion only damped."""
    zero = np.zeros(2)
    hold = TaskReference(end_effector_position(core.arm, hold_at), zero, zero)
    return core.compute(q, dq, zero, hold, False).tau


def set_stamp(header, ns):
    header.stamp.sec, header.stamp.nanosec = divmod(int(ns), 1_000_000_000)


class FakeArm:
    """Plays the simulator (and the trajectory node) for one controller under test."""

    def __init__(self, env, name="fake_arm"):
        self.context = Context()
        rclpy.init(context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        node = self.node
        self.state_pub = node.create_publisher(JointState, "/joint_states", RELIABLE)
        self.wrench_pub = node.create_publisher(WrenchStamped, "/ft_sensor/wrench", RELIABLE)
        self.reference_pub = node.create_publisher(MultiDOFJointTrajectory, "/idic/reference", LATCHED)
        self.commands = []  # (steady time, [torques])
        self.stamped = []  # /idic/command: (tick stamp ns, [torques])
        self.contact_forces = []  # WrenchStamped from /idic/contact_force
        self.command_sub = node.create_subscription(
            Float64MultiArray, "/effort_controller/commands",
            lambda msg: self.commands.append((time.monotonic(), list(msg.data))), RELIABLE,
        )
        node.create_subscription(
            WrenchStamped, "/idic/contact_force", self.contact_forces.append, RELIABLE
        )
        self.stamped_sub = node.create_subscription(
            JointState, "/idic/command",
            lambda msg: self.stamped.append(
                (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, list(msg.effort))),
            RELIABLE,
        )
        self.statuses = []  # the values of each /idic_controller/status received, as dicts
        node.create_subscription(
            DiagnosticStatus, "/idic_controller/status",
            lambda msg: self.statuses.append({kv.key: kv.value for kv in msg.values}), LATCHED,
        )
        self.parameters = AsyncParameterClient(node, "idic_controller")

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    # ---------------------------------------------------------------- spinning

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.01, max(0.0, deadline - time.monotonic())))

    def spin_until(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return bool(predicate())

    def status(self) -> dict:
        """The values of the controller's newest status ({} before the first)."""
        return self.statuses[-1] if self.statuses else {}

    def wait_for_status(self, predicate, timeout=30.0) -> bool:
        """Until the controller's newest status satisfies ``predicate`` (a dict -> bool)."""
        return self.spin_until(lambda: bool(self.statuses) and predicate(self.statuses[-1]), timeout)

    def wait_for_controller(self, timeout=60.0, log=None):
        """Until the controller's subscriptions and command publisher are matched with ours.

        With ``log`` (a callable giving the controller's log text, shown on failure), also until
        the controller's status reports our wrench publisher: matching is per side, and a
        lockstep controller waits for a tick's wrench only once its reader has matched our writer.
        """
        wrench = log is not None
        ok = self.spin_until(
            lambda: self.state_pub.get_subscription_count() > 0
            and (not wrench or self.wrench_pub.get_subscription_count() > 0)
            and self.command_sub.get_publisher_count() > 0
            and self.stamped_sub.get_publisher_count() > 0,
            timeout,
        )
        assert ok, "the controller did not come up (subscriptions/publisher not matched)"
        if wrench:
            seen = self.wait_for_status(lambda s: s.get("wrench_publishers") == "1", timeout)
            assert seen, f"the controller never reported our wrench publisher: {self.status()}\n{log()}"

    # ---------------------------------------------------------------- publishing

    def publish_state(self, stamp_ns, q, dq, names=JOINTS, effort=None):
        msg = JointState()
        set_stamp(msg.header, stamp_ns)
        msg.name = list(names)
        msg.position = [float(v) for v in q]
        msg.velocity = [float(v) for v in dq]
        msg.effort = [float(v) for v in (effort if effort is not None else [0.0] * len(names))]
        self.state_pub.publish(msg)

    def publish_wrench(self, stamp_ns, force, frame_id="ee_link"):
        msg = WrenchStamped()
        set_stamp(msg.header, stamp_ns)
        msg.header.frame_id = frame_id
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in force)
        self.wrench_pub.publish(msg)

    def tick(self, stamp_ns, q, dq, names=JOINTS, force=None, frame_id="ee_link", timeout=10.0):
        """Publish a tick (wrench first, then the state) and return the command it produced.

        Like the simulator, it re-publishes the tick every 0.2 s until a command arrives.
        """
        count = len(self.commands)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if force is not None:
                self.publish_wrench(stamp_ns, force, frame_id)
            self.publish_state(stamp_ns, q, dq, names)
            if self.spin_until(lambda: len(self.commands) > count, 0.2):
                return self.commands[count][1]
        raise AssertionError(f"no command for the tick stamped {stamp_ns} ns within {timeout} s")

    def no_command_for(self, seconds) -> bool:
        count = len(self.commands)
        self.spin_for(seconds)
        return len(self.commands) == count

    def publish_reference(self, start_ns, times, positions, velocities, accelerations, frame_id="base_link"):
        msg = MultiDOFJointTrajectory()
        set_stamp(msg.header, start_ns)
        msg.header.frame_id = frame_id
        msg.joint_names = ["ee"]
        for t, p, v, a in zip(times, positions, velocities, accelerations):
            point = MultiDOFJointTrajectoryPoint()
            tr = Transform()
            tr.translation.x, tr.translation.y = float(p[0]), float(p[1])
            tr.rotation.w = 1.0
            vel, acc = Twist(), Twist()
            vel.linear.x, vel.linear.y = float(v[0]), float(v[1])
            acc.linear.x, acc.linear.y = float(a[0]), float(a[1])
            point.transforms, point.velocities, point.accelerations = [tr], [vel], [acc]
            point.time_from_start.sec, point.time_from_start.nanosec = divmod(
                int(round(t * 1e9)), 1_000_000_000
            )
            msg.points.append(point)
        self.reference_pub.publish(msg)

    # ---------------------------------------------------------------- parameters

    def _wait(self, future, timeout=10.0):
        assert self.spin_until(future.done, timeout), "parameter service call timed out"
        return future.result()

    def set_parameters(self, **values):
        """[(successful, reason)] for each name=value, set through the SetParameters service."""
        assert self.parameters.wait_for_services(timeout_sec=10.0), "no parameter services"
        params = [Parameter(name, value=value) for name, value in values.items()]
        response = self._wait(self.parameters.set_parameters(params))
        return [(r.successful, r.reason) for r in response.results]

    def get_parameters(self, *names):
        assert self.parameters.wait_for_services(timeout_sec=10.0), "no parameter services"
        response = self._wait(self.parameters.get_parameters(list(names)))
        return [parameter_value_to_python(value) for value in response.values]


def plant_stand_in(nodes, env, tmp_path, source: str):
    """Test-only: a ``sitecustomize`` with ``source`` first on the PYTHONPATH of the processes
    ``nodes`` starts from now (a planted bug; production code has no hook)."""
    planted = tmp_path / "stand_in"
    planted.mkdir()
    (planted / "sitecustomize.py").write_text(source)
    nodes.env = dict(env, PYTHONPATH=os.pathsep.join(
        [str(planted)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]))


def pose_sender(arm):
    """target(x, y): a ~/target_pose to the controller from ``arm``'s node, taken before the
    next tick state (the callback has 0.5 s)."""
    from geometry_msgs.msg import PoseStamped

    pose_pub = arm.node.create_publisher(PoseStamped, "/idic_controller/target_pose", RELIABLE)

    def target(x, y):
        msg = PoseStamped()
        msg.header.frame_id = "base_link"
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.w = 1.0
        assert arm.spin_until(lambda: pose_pub.get_subscription_count() > 0, 10.0)
        pose_pub.publish(msg)
        arm.spin_for(0.5)

    return target


#: the planted-bug node tests' arm: gravity in its plane (the hold is not just damping)
GRAVITY = [0.0, -9.81, 0.0]
DAMPING = np.array([10.0, 5.0, 1.0])


def hold_command(q, dq):
    """The hold safe command of that arm written out: g(q) - D q' from Pinocchio."""
    import pinocchio as pin

    arm = load_arm_model(None, "ee_link", ["x", "y"], GRAVITY)
    return pin.computeGeneralizedGravity(arm.model, arm.model.createData(), q) - DAMPING * dq


def call_trigger(arm, name):
    """The controller's std_srvs/Trigger service ``name`` (stop, resume) called from ``arm``."""
    from std_srvs.srv import Trigger

    client = arm.node.create_client(Trigger, f"/idic_controller/{name}")
    assert client.wait_for_service(timeout_sec=10.0), name
    future = client.call_async(Trigger.Request())
    assert arm.spin_until(future.done, 10.0), name
    return future.result()


def start_planted_hold_controller(nodes, env, tmp_path, stand_in):
    """The controller (lockstep, hold safe command on the GRAVITY/DAMPING arm, no force
    feedback) with ``stand_in`` planted (:func:`plant_stand_in`): its process."""
    plant_stand_in(nodes, env, tmp_path, stand_in)
    return nodes.start("idic_controller", "-p", "use_force_feedback:=false", "-p",
                       f"gravity:={GRAVITY}", "-p", "safe_command:=hold", "-p",
                       f"hold_damping:={DAMPING.tolist()}")


def ticks_then_stream(arm, target, state):
    """Ticks 0 and 1 on the hold, a target (0.3, 0.1), tick 2 driven by the stream."""
    for k in range(2):
        arm.tick(k * PERIOD_NS, *state[k])
    target(0.3, 0.1)
    arm.tick(2 * PERIOD_NS, *state[2])
    assert arm.wait_for_status(lambda s: s.get("source") == "target_pose")


def assert_latched_callback_error(nodes, ctl, arm, state, message):
    """After a planted callback failure with ticks 0-2 of ``state`` run: the status says
    stopped by callback_error at the last tick (2), the process lives, ticks 3 and 4 get the
    hold's safe command, the log has one traceback and the stop line ending in ``message``
    (``callback: Error: text``)."""
    assert arm.wait_for_status(lambda s: s.get("envelope") == "stopped")
    status = arm.status()
    assert status["stopped_by"] == "callback_error", status
    assert status["stopped_at_ns"] == str(2 * PERIOD_NS), status  # the last tick
    assert ctl.poll() is None, nodes.log_text(ctl)
    for k in (3, 4):  # the safe command from the next tick, latched
        cmd = arm.tick(k * PERIOD_NS, *state[k])
        np.testing.assert_allclose(cmd, hold_command(*state[k]), rtol=0, atol=1e-9)
    log = nodes.log_text(ctl)
    assert log.count("Traceback") == 1, log
    assert f"stopped by callback_error at 0.008000 s: {message}" in log, log


def assert_resume_computes_again(ctl, arm, state):
    """~/resume after a callback_error stop: answered, running, ticks 5 and 6 computed again
    (not the hold's safe command), the process alive."""
    answer = call_trigger(arm, "resume")
    assert answer.success and "was: stopped by callback_error" in answer.message, answer
    assert arm.wait_for_status(lambda s: s.get("envelope") == "running")
    for k in (5, 6):
        cmd = arm.tick(k * PERIOD_NS, *state[k])
        assert np.abs(np.array(cmd) - hold_command(*state[k])).max() > 0.5, cmd
    assert ctl.poll() is None
