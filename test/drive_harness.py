"""Test side of the "drive the arm" node tests (no tests here; imported by them).

:func:`drive` runs the simulator and the controller in lockstep for ``duration`` s of sim time
with a client in the test process (:class:`Client`): it publishes ``~/target_pose``,
``~/target_twist`` and ``~/wrench_reference`` from a script called at every tick state (the
simulator's control-rate copy of it, so the script runs on sim time), and collects every tick:
the state, the controller's task error, command and contact force.  :class:`Run` has them by
tick, with the reference the controller tracked, x_d = x(q) + e (R_d = exp(e_o) R(q)), rebuilt
from the state and the published error.
"""

from __future__ import annotations

import os
import threading

import numpy as np
import pinocchio as pin
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import (PoseStamped, Transform, Twist, TwistStamped, Vector3Stamped,
                               WrenchStamped)
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from conftest import REPO, wait_until
from ddarm_idic.core.kinematics import end_effector_pose, jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import load_named_arm

PANDA = REPO / "config" / "panda.yaml"
PERIOD_NS = 4_000_000
DT = PERIOD_NS * 1e-9
NS = 1_000_000_000
#: The simulator's tick states at the control rate (only the client reads them: the simulator
#: waits for its reader, so the client has every tick from t = 0).
TICK_STATES = "/simulator/driver_rate/joint_states"
#: The controller's records: reliable, transient local, 1000 deep (late readers get every tick).
RECORD = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
DEEP = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50000,
                  reliability=ReliabilityPolicy.RELIABLE)
TARGET = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                    reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(header) -> int:
    return header.stamp.sec * NS + header.stamp.nanosec


def set_stamp(header, ns: int, frame: str):
    header.stamp.sec, header.stamp.nanosec = divmod(int(ns), NS)
    header.frame_id = frame


class Client:
    """The driving client and the observer, an rclpy node of its own spun in a thread."""

    def __init__(self, env, base_frame, script=None, name="drive_client"):
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE",
                                                              "LOCALHOST")
        self.base_frame = base_frame
        self.script = script  # script(client, tick_ns): what to publish at a tick state
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]),
                   signal_handler_options=SignalHandlerOptions.NO)
        node = self.node = rclpy.create_node(name, context=self.context)
        self.pose_pub = node.create_publisher(PoseStamped, "/idic_controller/target_pose", TARGET)
        self.twist_pub = node.create_publisher(TwistStamped, "/idic_controller/target_twist",
                                               TARGET)
        self.wrench_pub = node.create_publisher(WrenchStamped, "/idic_controller/wrench_reference",
                                                TARGET)
        self.reference_pub = node.create_publisher(MultiDOFJointTrajectory, "/idic/reference",
                                                   LATCHED)
        self.sources = []  # the ``source`` of each controller status, repeats left out
        node.create_subscription(DiagnosticStatus, "/idic_controller/status", self._on_status,
                                 LATCHED)
        self.states, self.errors, self.orientation_errors = {}, {}, {}
        self.commands, self.forces = {}, {}
        self.script_errors = []
        node.create_subscription(JointState, TICK_STATES, self._on_state, DEEP)
        vec = lambda store: lambda m: store.__setitem__(  # noqa: E731
            stamp_ns(m.header), np.array([m.vector.x, m.vector.y, m.vector.z]))
        self.readers = [
            node.create_subscription(Vector3Stamped, "/idic/task_error", vec(self.errors), RECORD),
            node.create_subscription(Vector3Stamped, "/idic/orientation_error",
                                     vec(self.orientation_errors), RECORD),
            node.create_subscription(JointState, "/idic/command", lambda m: (
                self.commands.__setitem__(stamp_ns(m.header), np.array(m.effort))), RECORD),
            node.create_subscription(WrenchStamped, "/idic/contact_force", lambda m: (
                self.forces.__setitem__(stamp_ns(m.header), np.array(
                    [m.wrench.force.x, m.wrench.force.y, m.wrench.force.z]))), RECORD),
        ]
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:  # shutdown while waiting
                if self._running:
                    raise

    def close(self):
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()

    def _on_state(self, msg):
        t = stamp_ns(msg.header)
        self.states[t] = (np.array(msg.position), np.array(msg.velocity))
        if self.script is not None:
            try:
                self.script(self, t)
            except Exception as exc:  # shown by the test, not lost in the spin thread
                self.script_errors.append(repr(exc))

    def _on_status(self, msg):
        source = {kv.key: kv.value for kv in msg.values}.get("source")
        if not self.sources or self.sources[-1] != source:
            self.sources.append(source)

    # ------------------------------------------------------------------ publishing

    def reference(self, start_ns, path, duration, rate=250.0):
        """/idic/reference: ``path.sample(t)`` -> (p, v, a) planar 2-vectors, 0..duration."""
        msg = MultiDOFJointTrajectory()
        set_stamp(msg.header, start_ns, self.base_frame)
        msg.joint_names = ["ee"]
        for t in np.arange(0.0, duration + 1e-9, 1.0 / rate):
            p, v, a = path.sample(t)
            point = MultiDOFJointTrajectoryPoint()
            tr, vel, acc = Transform(), Twist(), Twist()
            tr.translation.x, tr.translation.y = float(p[0]), float(p[1])
            tr.rotation.w = 1.0
            vel.linear.x, vel.linear.y = float(v[0]), float(v[1])
            acc.linear.x, acc.linear.y = float(a[0]), float(a[1])
            point.transforms, point.velocities, point.accelerations = [tr], [vel], [acc]
            point.time_from_start.sec, point.time_from_start.nanosec = divmod(
                int(round(t * NS)), NS)
            msg.points.append(point)
        self.reference_pub.publish(msg)

    def pose(self, position, quaternion=(0.0, 0.0, 0.0, 1.0), frame=None, t_ns=0):
        msg = PoseStamped()
        set_stamp(msg.header, t_ns, self.base_frame if frame is None else frame)
        p, o = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = (float(v) for v in position)
        o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
        self.pose_pub.publish(msg)

    def twist(self, linear, angular=(0.0, 0.0, 0.0), frame=None, t_ns=0):
        msg = TwistStamped()
        set_stamp(msg.header, t_ns, self.base_frame if frame is None else frame)
        v, w = msg.twist.linear, msg.twist.angular
        v.x, v.y, v.z = (float(x) for x in linear)
        w.x, w.y, w.z = (float(x) for x in angular)
        self.twist_pub.publish(msg)

    def wrench(self, force, torque=(0.0, 0.0, 0.0), frame=None, t_ns=0):
        msg = WrenchStamped()
        set_stamp(msg.header, t_ns, self.base_frame if frame is None else frame)
        f, m = msg.wrench.force, msg.wrench.torque
        f.x, f.y, f.z = (float(x) for x in force)
        m.x, m.y, m.z = (float(x) for x in torque)
        self.wrench_pub.publish(msg)

    def wait_for_controller(self, timeout=60.0) -> bool:
        """Until the controller's three input readers and its records are matched with ours."""
        return wait_until(lambda: all(p.get_subscription_count() > 0 for p in (
            self.pose_pub, self.twist_pub, self.wrench_pub)) and all(
            r.get_publisher_count() > 0 for r in self.readers[:1] + self.readers[2:]), timeout)


class Run:
    """What a run left: every tick (stamp ns) with state, error, command and contact force."""

    def __init__(self, client, arm, logs):
        self.arm, self.logs = arm, logs
        self.sources = list(client.sources)
        ticks = sorted(set(client.states) & set(client.errors) & set(client.commands))
        self.t_ns = np.array(ticks)
        self.t = self.t_ns * 1e-9
        self.q = np.array([client.states[t][0] for t in ticks])
        self.dq = np.array([client.states[t][1] for t in ticks])
        self.e = np.array([client.errors[t] for t in ticks])
        self.commands = np.array([client.commands[t] for t in ticks])
        self.force = np.array([client.forces.get(t, np.full(3, np.nan)) for t in ticks])
        self.p = np.empty((len(ticks), 3))
        self.R = np.empty((len(ticks), 3, 3))
        for i, q in enumerate(self.q):
            self.p[i], self.R[i] = end_effector_pose(arm, q)
        axes = arm.position_axes
        self.x = self.p[:, axes]  # the task's position rows of the arm
        self.x_d = self.x + self.e[:, axes]
        if arm.has_orientation:
            self.e_o = np.array([client.orientation_errors[t] for t in ticks])
            self.R_d = np.array([np.asarray(pin.exp3(e)) @ R for e, R in zip(self.e_o, self.R)])

    def at(self, seconds) -> int:
        """Index of the first tick at or after ``seconds``."""
        return int(np.searchsorted(self.t_ns, int(round(seconds * NS))))

    def reference_speed(self):
        """|x_d'| from first differences of x_d (means over a tick: never above the peak)."""
        return np.linalg.norm(np.diff(self.x_d, axis=0), axis=1) / DT

    def reference_acceleration(self):
        """|x_d''| from second differences (a weighted mean over two ticks: never above it)."""
        return np.linalg.norm(np.diff(self.x_d, 2, axis=0), axis=1) / DT**2

    def rotation_rates(self):
        """|omega_d| and |omega_d'| from first and second differences of R_d."""
        turns = np.array([np.asarray(pin.log3(b @ a.T))
                          for a, b in zip(self.R_d[:-1], self.R_d[1:])])
        w = turns / DT
        return np.linalg.norm(w, axis=1), np.linalg.norm(np.diff(w, axis=0), axis=1) / DT

    def largest_command_step(self) -> float:
        return float(np.abs(np.diff(self.commands, axis=0)).max())

    def arm_speed(self):
        """|x'| of the arm (task position rows) at each tick, from J q'."""
        mp = len(self.arm.position_axes)
        return np.array([np.linalg.norm((jacobian(self.arm, q) @ dq)[:mp])
                         for q, dq in zip(self.q, self.dq)])


def planar_arm():
    return load_arm_model()


def panda_arm():
    return load_named_arm("panda", "pose")


def drive(nodes, ros_env, duration, script=None, before=None, panda=False, controller=(),
          simulator=(), wait_log="it drives from the next tick"):
    """Run the simulator and the controller in lockstep for ``duration`` s with a client.

    ``before(client)`` publishes what the first tick must have (then the controller's log line
    ``wait_log``, unless None, is waited for before the simulator starts);
    ``script(client, t_ns)`` runs at every tick state.  Returns the :class:`Run`."""
    params = PANDA if panda else None
    kw = {} if params is None else {"params_file": params}
    arm = panda_arm() if panda else planar_arm()
    client = Client(ros_env, arm.base_frame, script)
    try:
        ctl = nodes.start("idic_controller", *controller, **kw)
        assert client.wait_for_controller(), nodes.log_text(ctl)
        if before is not None:
            before(client)
        if before is not None and wait_log:
            assert wait_until(lambda: wait_log in nodes.log_text(ctl), 30.0), nodes.log_text(ctl)
        sim = nodes.start("simulator", "-p", f"duration:={duration}", "-p",
                          f"wait_for_subscribers:=['{TICK_STATES}']", *simulator, **kw)
        assert wait_until(lambda: sim.poll() is not None, 600.0), nodes.log_text(sim)
        assert sim.returncode == 0, nodes.log_text(sim)
        last = int(round(duration * NS)) // PERIOD_NS * PERIOD_NS - PERIOD_NS
        assert wait_until(lambda: all(last in c for c in (
            client.errors, client.commands, client.forces)), 30.0), (
            len(client.errors), nodes.log_text(ctl)[-3000:])
        logs = nodes.log_text(ctl)
        assert nodes.stop(ctl) == 0, logs[-3000:]
        assert not client.script_errors, client.script_errors
        return Run(client, arm, logs)
    finally:
        client.close()
