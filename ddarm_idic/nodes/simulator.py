"""`simulator`: the paper's arm against the wall, integrated at 25 kHz, as a ROS 2 node.

Pinocchio forward dynamics through :class:`ddarm_idic.core.simulation.ArmSimulator`
(40 us steps, the wall contact of :class:`ddarm_idic.core.contact.Wall`, URDF effort
limits), torque zero-order-held between commands.  Topics and the lockstep protocol
are those of ``docs/interfaces.md``:

* every step k: ``/ft_sensor/wrench`` (WrenchStamped), then ``/joint_states``
  (JointState: position, velocity, effort = applied clipped torque), both stamped
  t_k = k * dt in integer nanoseconds;
* every control tick (k multiple of N = integration_rate / control_rate):
  ``/clock`` = t_k, and copies of the tick's wrench and JointState on
  ``/simulator/driver_rate/wrench`` and ``/simulator/driver_rate/joint_states`` (the
  same messages, published again at the control rate, re-publications included):
  the simulated setup (bringup, the launch file) remaps the controller's inputs to
  them, so the controller receives 500 messages per second of sim time instead of
  50 000 and its cost does not grow with the integration rate; a real driver's
  ``/joint_states`` stays the controller's default input.  Runtime parameter
  ``driver_rate_copies`` (default true) switches them: bringup starts a lockstep simulator
  with false and turns them on once the controller has its reference, so that the
  controller's first tick (its first copy) always has the path (a deterministic run);
* ``mode: lockstep``: after the tick state it waits for a command on
  ``/effort_controller/commands``, re-publishing the tick every 0.1 s of wall time;
  commands received before the tick state are discarded; after
  ``lockstep_timeout`` s without one it applies ``on_lockstep_timeout`` (``wait``:
  sim time stays frozen, throttled warning; ``zero_torque``: the next N steps run
  with zero torque); a valid command is held over the next N steps;
* ``mode: realtime``: integration paced to the wall clock, the newest command taken
  every millisecond of sim time (a 1 kHz driver loop); if it cannot keep up it logs
  the achieved real-time factor.

The integration loop runs in the main thread, not in executor callbacks: commands
are taken from the subscription directly (lockstep: waited for on a wait set of the
command subscription alone), parameter services are served by ``spin_once`` between
ticks (lockstep: at most every 50 ms of wall time, an executor turn costs ~0.5 ms), and
the step publishes pre-serialized messages: each message is serialized once by rclpy
(:class:`ddarm_idic.ros.serialized.SerializedTemplate`), then its stamp and float64 fields are patched in place in
the CDR bytes (numpy views) and the bytes published
(``rclpy_internal.serialized_publisher``): half the CPU of publishing a message object.

With ``duration`` > 0 it stops at the first tick at or after that sim time, logs a
one-line ``summary`` (``key=value`` pairs: steps, sim time, wall time, steps/s,
peak contact force, first contact time, commands) and exits 0.
"""

from __future__ import annotations

import array
import math
import signal
import sys
import time

import numpy as np
import pinocchio as pin
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.initial import DEFAULT_SEED, InitialConfigurationError, initial_configuration
from ddarm_idic.core.kinematics import end_effector_position, frame_rotation
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.payload import MAX_PAYLOAD_MASS, Payload, payload_problem
from ddarm_idic.core.robots import ARMS
from ddarm_idic.core.simulation import INTEGRATORS, ArmSimulator
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.rclpy_internal import SubscriptionWaitSet, serialized_publisher, take
from ddarm_idic.ros.serialized import CDR_STAMP, joint_state_template, wrench_template

NODE_NAME = "simulator"
MODES = ("lockstep", "realtime")
STAMP_CLOCKS = ("sim", "system")
TIMEOUT_ACTIONS = ("wait", "zero_torque")
REPUBLISH_PERIOD = 0.1  # s of wall time between re-publications of a waiting tick
SERVE_PERIOD = 0.05  # lockstep: s of wall time between executor turns (parameter services)
REALTIME_COMMAND_RATE = 1000.0  # Hz of sim time: how often realtime mode takes the newest command
RTF_LOG_PERIOD = 5.0  # s of wall time between real-time-factor reports when behind
STATE_QOS_DEPTH = 100000  # 4 s of 25 kHz writer history: a reliable reader (the recorder) that falls
# behind under CPU load still gets every sample (1000 = 40 ms lost 348 states in a loaded run; with
# the faster loop 25000 = 1 s lost 660 in one of three loaded runs)

STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE
)
COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE
)
#: Control-rate copies of the tick state and wrench (module docstring); the simulated setup's
#: remaps of the controller's inputs (ddarm_idic/cli/bringup.py, launch/) name these.
DRIVER_RATE_STATE_TOPIC = "/simulator/driver_rate/joint_states"
DRIVER_RATE_WRENCH_TOPIC = "/simulator/driver_rate/wrench"
#: The topics this node publishes, by their interface names (docs/interfaces.md).
PUBLISHED_TOPICS = ("/joint_states", "/ft_sensor/wrench", "/clock", DRIVER_RATE_STATE_TOPIC,
                    DRIVER_RATE_WRENCH_TOPIC)
#: a reader of the copies (the controller) needs only the newest; 10 covers a burst of
#: re-publications of a waiting tick
DRIVER_RATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE
)
#: 4 s of ticks: a lagging recorder still gets every /clock (10 could be overwritten before a resend)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE
)


class SimulatorNode(Node):
    """Parameters, publishers and the integration loop (:meth:`run`)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        self.arm = P.load_model(self)
        arm = self.arm
        n, m = arm.n, arm.m
        self.command_order = P.joint_order(arm, self.get_parameter("joints").value)
        self.validation = P.ParameterValidation(
            self, self._checks(), cross_check=self._cross_check, on_applied=self._on_applied
        )
        self.validation.validate_current()
        why = self._cross_check(self.validation.current_values())
        if why:
            raise P.StartupError(why)
        P.report_unknown_overrides(self)

        get = lambda name: self.get_parameter(name).value  # noqa: E731
        self.integration_rate = get("integration_rate")
        self.control_rate = get("control_rate")
        self.substeps = int(round(self.integration_rate / self.control_rate))
        self.dt_ns = int(round(1e9 / self.integration_rate))
        self.mode = get("mode")
        self.system_clock = self.mode == "realtime" and get("stamp_clock") == "system"
        self._stamp_offset_ns = 0  # stamp = offset + sim time (system clock: set when running)
        self.wrench_frame_id = arm.frame_id(get("wrench_frame"))
        self._apply_runtime(self.validation.current_values())

        q0 = self._initial_configuration(get("initial_ee_position"), get("initial_joint_positions"))
        self.get_logger().info(f"model: {self._model_text()}")
        payload = Payload(get("payload_mass"), tuple(get("payload_com")),
                          tuple(get("payload_inertia")))
        self._payload_on = not payload.empty  # the wrench carries the tool at every step
        self.sim = ArmSimulator(
            arm, self.wall, q0, dt=self.dt_ns * 1e-9, integrator=get("integrator"),
            payload=payload,
        )
        self.sim.set_torque(np.zeros(n))

        # -- messages, serialized once and patched in place ---------------------------
        self.state_template = joint_state_template(arm.joint_names)
        self._position, self._velocity, self._effort = self.state_template.fields
        self.wrench_template = wrench_template(get("wrench_frame"))
        self._force_vector = self.wrench_template.fields[0]
        self._force_base = np.zeros(3)
        self._force_nonzero = False  # whether the published force fields are non-zero
        self._stamp_ns = 0  # the stamp of the current step's messages
        self.clock_msg = Clock()
        self._zero_torque = np.zeros(n)
        self._command_torque = np.zeros(n)
        self._task_axes = arm.task_axes
        self._m = m

        # -- ROS interfaces ----------------------------------------------------------
        self.wrench_pub = self.create_publisher(WrenchStamped, "/ft_sensor/wrench", STATE_QOS)
        self.state_pub = self.create_publisher(JointState, "/joint_states", STATE_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", CLOCK_QOS)
        self.driver_rate_wrench_pub = self.create_publisher(
            WrenchStamped, DRIVER_RATE_WRENCH_TOPIC, DRIVER_RATE_QOS)
        self.driver_rate_state_pub = self.create_publisher(
            JointState, DRIVER_RATE_STATE_TOPIC, DRIVER_RATE_QOS)
        self._publish_wrench = serialized_publisher(self.wrench_pub)
        self._publish_state = serialized_publisher(self.state_pub)
        self.command_sub = self.create_subscription(
            Float64MultiArray, "/effort_controller/commands", self._on_command_msg, COMMAND_QOS
        )

        # -- counters for the summary --------------------------------------------------
        self.commands_received = 0
        self.commands_rejected = 0
        self.commands_discarded = 0  # arrived before a tick state (late duplicates)
        self.lockstep_timeouts = 0
        self._command_pending = False  # a valid command arrived since the last tick
        self.peak_force = 0.0
        self.first_contact_ns = None
        self.wall_start = None
        self.wall_first_command = None

        x0 = end_effector_position(arm, self.sim.q)
        self.get_logger().info(
            f"{self.mode} mode, {self.integration_rate:g} Hz integration ({self.integrator_name}), "
            f"{self.control_rate:g} Hz ticks (N = {self.substeps}); start at rest, "
            f"q0 = {np.round(self.sim.q, 6).tolist()} rad, x0 = {np.round(x0, 6).tolist()} m; "
            f"{self._contact_text()}"
            + (f"; stops after {self.duration:g} s of sim time" if self.duration > 0 else "")
        )

    # ------------------------------------------------------------------ parameters

    def _declare_parameters(self):
        P.declare_model_parameters(self)
        d = P.declare
        d(self, "integration_rate", 25000.0, "integration steps per second of sim time (Hz)",
          read_only=True, floating_point_range=P.float_range(1.0, 1.0e6))
        d(self, "control_rate", 250.0,
          "lockstep tick and /clock rate (Hz); integration_rate / control_rate must be an integer",
          read_only=True, floating_point_range=P.float_range(1.0, 1.0e5))
        d(self, "integrator", "semi_implicit_euler",
          f"integration scheme: {' | '.join(INTEGRATORS)}", read_only=True)
        d(self, "mode", "lockstep",
          "lockstep (wait for a command at every tick) | realtime (paced to the wall clock)",
          read_only=True)
        d(self, "stamp_clock", "sim",
          "realtime mode: sim (states stamped with sim time, /clock published) | system (a "
          "hardware loop: stamped with the system-clock time they describe, no /clock, the "
          "newest command taken at the wall time of every 1 ms driver period)", read_only=True)
        d(self, "lockstep_timeout", 1.0,
          "s of wall time without a command at a tick before on_lockstep_timeout applies",
          floating_point_range=P.float_range(0.0, 3600.0))
        d(self, "on_lockstep_timeout", "wait",
          "wait (sim time frozen, tick re-published, throttled warning) | "
          "zero_torque (the next control period runs with zero torque)")
        d(self, "duration", 0.0,
          "s of sim time after which the node logs a summary and exits 0; 0 runs forever",
          floating_point_range=P.float_range(0.0, 1.0e7))
        d(self, "initial_ee_position", [0.2, 0.0],
          "end-effector start point (the task's position rows, m); q0 is the optimum of "
          "initial_objective on the self-motion there",
          read_only=True)
        d(self, "initial_ee_orientation", [],
          "start orientation of the end-effector frame (a unit quaternion x, y, z, w in the base "
          "frame) for a task with orientation rows; empty for a position task",
          read_only=True)
        d(self, "initial_objective", "manipulability",
          f"objective whose null-space optimum is q0 ({' | '.join(OBJECTIVES)}): the controller's "
          "objective, so that the null motion starts at rest", read_only=True)
        d(self, "initial_seed", [],
          "joint positions (model order) the optimum is searched from; empty: the named arm's "
          "(the Panda's ready posture) or the planar arm's elbow configuration", read_only=True)
        d(self, "initial_joint_positions", [],
          "explicit q0 (rad, model joint order); empty: optimum at initial_ee_position",
          read_only=True)
        d(self, "wall_enabled", True, "whether the wall (contact) exists")
        d(self, "wall_position", 0.65, "the paper's wall surface: x (along the first task axis) in m, "
          "[-1000, 1000]; used when wall_normal is empty")
        d(self, "wall_point", [], "a point of the contact plane (base frame, m, 3 values); empty "
          "with wall_normal: the paper's wall at wall_position")
        d(self, "wall_normal", [], "normal of the contact plane (base frame, 3 values, normalised), "
          "pointing into the obstacle: the end-effector origin is free where normal . (p - point) "
          "<= 0; empty with wall_point: the paper's wall")
        d(self, "wall_stiffness", 200000.0, "wall contact stiffness K_e (N/m)",
          floating_point_range=P.float_range(0.0, 1.0e9))
        d(self, "driver_rate_copies", True,
          "publish the tick's state and wrench again on /simulator/driver_rate/* (the simulated "
          "setup's controller inputs); bringup turns them on once the controller has its reference")
        d(self, "wait_for_peers", False,
          "realtime mode: start the clock only once a controller is matched (a publisher of "
          "/effort_controller/commands, a subscriber of the states it takes) and, with sim stamps, "
          "/clock has two subscribers (controller and trajectory node): a real-time run does not "
          "begin before discovery has connected its nodes (bringup sets it)", read_only=True)
        d(self, "wait_for_subscribers", [],
          "topics of this node's publishers (/joint_states, /ft_sensor/wrench, /clock, "
          "/simulator/driver_rate/*) that must each have a matched subscription before anything is "
          "published (no t = 0 state, no /clock), so that a recorder started with the simulator gets "
          "every step whatever discovery's timing; any subscriber counts, so name topics only the "
          "recorder reads: bringup --record sets the 25 kHz topics the recorder records; empty: no wait",
          read_only=True, empty_type=Parameter.Type.STRING_ARRAY)
        d(self, "wrench_frame", "ee_link",
          "frame /ft_sensor/wrench is expressed in (the force acts at the ee_frame origin)",
          read_only=True)
        d(self, "payload_mass", 0.0, "kg of a tool the simulated arm carries on its end-effector "
          "(unknown to the controller unless declared there too); the F/T wrench then includes "
          "the force that holds and accelerates it, m (a_c - g)", read_only=True,
          floating_point_range=P.float_range(0.0, MAX_PAYLOAD_MASS))
        d(self, "payload_com", [0.0, 0.0, 0.0], "its centre of mass (m, end-effector frame)",
          read_only=True)
        d(self, "payload_inertia", [0.0] * 6, "its inertia about the centre of mass (kg m^2, "
          "end-effector axes: ixx iyy izz ixy ixz iyz)", read_only=True)

    def _checks(self) -> dict:
        arm_n = self.arm.n
        task_m = len(self.arm.position_axes)
        return {
            "integration_rate": P.positive,
            "control_rate": P.positive,
            "integrator": P.one_of(INTEGRATORS),
            "mode": P.one_of(MODES),
            "stamp_clock": P.one_of(STAMP_CLOCKS),
            "lockstep_timeout": P.non_negative,
            "on_lockstep_timeout": P.one_of(TIMEOUT_ACTIONS),
            "duration": P.non_negative,
            "wait_for_subscribers": self._published_topics_check,
            "initial_ee_position": P.length(task_m, P.finite),
            "initial_joint_positions": lambda v: None
            if len(v) == 0
            else P.length(arm_n, P.finite)(v),
            "initial_seed": lambda v: None if len(v) == 0 else P.length(arm_n, P.finite)(v),
            "initial_ee_orientation": _quaternion_check,
            "initial_objective": P.one_of(OBJECTIVES),
            "wall_point": lambda v: None if len(v) == 0 else P.length(3, P.in_range(-1000.0, 1000.0))(v),
            "wall_normal": _normal_check,
            # bounded: a wall at -1e300 m would push K_e * 1e300 N (inf, then NaN) on the arm
            "wall_position": P.in_range(-1000.0, 1000.0),
            "wall_stiffness": P.non_negative,
            "wrench_frame": lambda v: None
            if self.arm.model.existFrame(v)
            else f"frame '{v}' is not in the model",
            "payload_mass": lambda v: payload_problem(v, (0.0,) * 3, (0.0,) * 6),
            "payload_com": lambda v: payload_problem(0.0, v, (0.0,) * 6),
            "payload_inertia": lambda v: payload_problem(0.0, (0.0,) * 3, v),
        }

    @staticmethod
    def _cross_check(values: dict):
        if (len(values["wall_point"]) == 0) != (len(values["wall_normal"]) == 0):
            return ("wall_point and wall_normal go together: both 3 values (a contact plane) or "
                    "both empty (the paper's wall at wall_position)")
        ratio = values["integration_rate"] / values["control_rate"]
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            return (
                f"integration_rate / control_rate must be a positive integer, got "
                f"{values['integration_rate']:g} / {values['control_rate']:g} = {ratio:g}"
            )
        if abs(1e9 / values["integration_rate"] - round(1e9 / values["integration_rate"])) > 1e-6:
            return "integration_rate must give a step of an integer number of nanoseconds"
        return None

    def _apply_runtime(self, values: dict):
        """Values that may change while running (applied between steps)."""
        self.lockstep_timeout = values["lockstep_timeout"]
        self.on_lockstep_timeout = values["on_lockstep_timeout"]
        self.duration = values["duration"]
        self.driver_rate_copies = values["driver_rate_copies"]
        self.end_step = (
            math.ceil(round(self.duration * 1e9) / self.dt_ns) if self.duration > 0 else None
        )
        if not values["wall_enabled"]:
            self.wall = None
        elif len(values["wall_normal"]):
            self.wall = ContactPlane.through(values["wall_point"], values["wall_normal"],
                                             values["wall_stiffness"])
        else:
            self.wall = Wall(position=values["wall_position"], stiffness=values["wall_stiffness"])

    def _on_applied(self, params):
        self._apply_runtime(self.validation.current_values())
        if hasattr(self, "sim"):
            self.sim.wall = self.wall
        self.get_logger().info(
            "parameters set: " + ", ".join(f"{p.name}={p.value!r}" for p in params)
        )

    @property
    def integrator_name(self) -> str:
        return self.get_parameter("integrator").value

    def _initial_configuration(self, x0, q0):
        if len(q0) > 0:
            return np.array(q0, dtype=float)
        arm = self.arm
        get = lambda name: self.get_parameter(name).value  # noqa: E731
        orientation = list(get("initial_ee_orientation"))
        if arm.has_orientation and not orientation:
            raise P.StartupError(
                "initial_ee_orientation: the task has orientation rows: give the start "
                "orientation (a unit quaternion x, y, z, w) or initial_joint_positions")
        seed = list(get("initial_seed"))
        if not seed:
            spec = ARMS.get(get("arm"))
            if spec is not None and spec.seed is not None:
                seed = list(spec.seed)
            elif arm.n == len(DEFAULT_SEED):
                seed = list(DEFAULT_SEED)
            else:
                raise P.StartupError(
                    f"initial_seed: no default seed for a {arm.n}-joint arm: give initial_seed "
                    "(joint positions near the start) or initial_joint_positions")
        rotation = None
        if orientation:
            x, y, z, w = orientation
            rotation = np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix())
        try:
            return initial_configuration(arm, x0=np.array(x0, dtype=float), seed=seed,
                                         rotation=rotation, objective=get("initial_objective"))
        except InitialConfigurationError as exc:
            raise P.StartupError(f"initial_ee_position {list(x0)}: {exc}") from None

    def _model_text(self) -> str:
        arm = self.arm
        return (f"{arm.n} joints {list(arm.joint_names)}, end-effector {arm.ee_frame}, task rows "
                f"{arm.task_axes.tolist()} (m = {arm.m}), gravity {arm.model.gravity.linear.tolist()} m/s^2")

    def _contact_text(self) -> str:
        wall = self.wall
        if wall is None:
            return "wall disabled"
        if isinstance(wall, ContactPlane):
            return (f"contact plane through {list(wall.point)} m, normal {np.round(wall.normal, 6).tolist()}, "
                    f"K_e = {wall.stiffness:g} N/m")
        return f"wall at x = {wall.position:g} m, K_e = {wall.stiffness:g} N/m"

    # ------------------------------------------------------------------ commands

    def _on_command_msg(self, msg):
        self._accept_command(msg)

    def _accept_command(self, msg) -> bool:
        data = msg.data
        n = self.arm.n
        if len(data) != n:
            self.commands_rejected += 1
            self.get_logger().warn(
                f"rejected command with {len(data)} values (expected {n}, joints "
                f"{list(self.get_parameter('joints').value)})",
                throttle_duration_sec=1.0,
            )
            return False
        values = np.frombuffer(data, dtype=float) if isinstance(data, array.array) else np.asarray(data, dtype=float)
        if not np.isfinite(values).all():
            self.commands_rejected += 1
            self.get_logger().warn(
                f"rejected command with non-finite values {values.tolist()}",
                throttle_duration_sec=1.0,
            )
            return False
        self._command_torque[self.command_order] = values
        self.commands_received += 1
        self._command_pending = True
        if self.wall_first_command is None:
            self.wall_first_command = time.monotonic()
        return True

    def _take_commands(self, discard: bool) -> bool:
        """Take every command queued in the subscription (no executor); True if one was valid."""
        sub = self.command_sub
        taken = False
        while True:
            got = take(sub, raw=False)
            if got is None:
                break
            taken = True
            if discard:
                self.commands_discarded += 1
            else:
                self._accept_command(got[0])
        if discard:
            self._command_pending = False
        return taken

    # ------------------------------------------------------------------ publishing

    def _publish_step(self):
        """Wrench, then JointState, for the simulator's current step."""
        sim = self.sim
        stamp_ns = self._stamp_ns = self._stamp_offset_ns + sim.step_count * self.dt_ns
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        state, wrench = self.state_template, self.wrench_template
        CDR_STAMP.pack_into(state.buffer, state.stamp_offset, sec, nanosec)
        CDR_STAMP.pack_into(wrench.buffer, wrench.stamp_offset, sec, nanosec)
        force = sim.force
        if self._payload_on:
            self._tool(force, sim.step_count)
        elif any(force.tolist()):  # ~10x cheaper than ndarray.any() for m = 2
            self._contact(force, sim.step_count)
        elif self._force_nonzero:
            self._force_vector[:] = 0.0
            self._force_nonzero = False
        self._position[:] = sim.q
        self._velocity[:] = sim.dq
        self._effort[:] = sim.tau
        self._publish_wrench(wrench.buffer)
        self._publish_state(state.buffer)

    def _contact(self, force, step):
        """Fill the wrench with f (on the environment) expressed in wrench_frame."""
        magnitude = float(np.sqrt(force @ force))
        if magnitude > self.peak_force:
            self.peak_force = magnitude
        if self.first_contact_ns is None:
            self.first_contact_ns = step * self.dt_ns
        # the contact's force on the environment in the base frame (3), whatever the task rows
        base = self.sim.contact_force
        rotation = frame_rotation(self.arm, self.sim.q, self.wrench_frame_id)
        self._force_vector[:] = rotation.T @ base
        self._force_nonzero = True

    def _tool(self, force, step):
        """With a payload: the wrench is the sensor's, contact force plus the tool's load."""
        if any(force.tolist()):
            magnitude = float(np.sqrt(force @ force))
            self.peak_force = max(self.peak_force, magnitude)
            if self.first_contact_ns is None:
                self.first_contact_ns = step * self.dt_ns
        self._force_vector[:] = self.sim.sensor_force(self.wrench_frame_id)
        self._force_nonzero = True

    def _publish_driver_rate(self):
        """The control-rate copies of the current step's wrench and state (a tick)."""
        if not self.driver_rate_copies:
            return
        self.driver_rate_wrench_pub.publish(bytes(self.wrench_template.buffer))
        self.driver_rate_state_pub.publish(bytes(self.state_template.buffer))

    def _publish_tick(self):
        self._publish_step()
        self._publish_driver_rate()
        if not self.system_clock:
            clock = self.clock_msg.clock
            clock.sec, clock.nanosec = divmod(self._stamp_ns, 1_000_000_000)
            self.clock_pub.publish(self.clock_msg)

    # ------------------------------------------------------------------ loops

    def run(self, executor):
        """Integrate until ``duration`` (returns True) or shutdown (raises)."""
        self._wait_for_subscribers(executor, list(self.get_parameter("wait_for_subscribers").value))
        if self.mode == "realtime" and self.get_parameter("wait_for_peers").value:
            self._wait_for_peers(executor)
        self.wall_start = time.monotonic()
        if self.mode == "lockstep":
            self._run_lockstep(executor)
        elif self.system_clock:
            self._run_hardware_loop(executor)
        else:
            self._run_realtime(executor)
        self.log_summary()
        return True

    def _publishers_by_topic(self) -> dict:
        """This node's publishers by their interface names (:data:`PUBLISHED_TOPICS`)."""
        return dict(zip(PUBLISHED_TOPICS, (self.state_pub, self.wrench_pub, self.clock_pub,
                                           self.driver_rate_state_pub, self.driver_rate_wrench_pub)))

    @staticmethod
    def _published_topics_check(value):
        unknown = [t for t in value if t not in PUBLISHED_TOPICS]
        if unknown:
            return f"{unknown} not among the simulator's topics {list(PUBLISHED_TOPICS)}"
        return None

    def _wait_for_subscribers(self, executor, topics):
        """``wait_for_subscribers``: nothing is published (no t = 0 state, no /clock) until each
        named writer is matched with a reader: a recorder matched after the first steps would miss
        them (these writers are VOLATILE).  Matched, not merely seen in the graph: a reader only
        gets what a writer sends after the writer has matched it."""
        if not topics:
            return
        publishers = self._publishers_by_topic()
        counts = lambda: {t: publishers[t].get_subscription_count() for t in topics}  # noqa: E731
        text = lambda c: ", ".join(f"{t} {n}" for t, n in c.items())  # noqa: E731
        since = reported = time.monotonic()
        while min(counts().values()) < 1:
            executor.spin_once(timeout_sec=0.01)
            now = time.monotonic()
            if now - reported >= RTF_LOG_PERIOD:
                reported = now
                self.get_logger().info(
                    f"waiting {now - since:.0f} s for a matched subscriber of each of {list(topics)} "
                    f"(now: {text(counts())}) before the first step (wait_for_subscribers)")
        self.get_logger().info(
            f"subscribers matched after {time.monotonic() - since:.2f} s ({text(counts())}); starting")

    def _peers_matched(self) -> bool:
        state_pub = self.driver_rate_state_pub if self.driver_rate_copies else self.state_pub
        return (self.command_sub.get_publisher_count() >= 1
                and state_pub.get_subscription_count() >= 1
                and (self.system_clock or self.clock_pub.get_subscription_count() >= 2))

    def _wait_for_peers(self, executor):
        """``wait_for_peers``: serve parameters until discovery has matched the controller (and,
        on sim time, the trajectory node's /clock), then start; a real-time simulator that ran
        before would integrate seconds of the run with nobody commanding or planning it."""
        self.get_logger().info("realtime: waiting for the controller and the /clock subscribers before starting")
        since = time.monotonic()
        while not self._peers_matched():
            executor.spin_once(timeout_sec=0.05)
        self.get_logger().info(f"realtime: peers matched after {time.monotonic() - since:.2f} s; starting")

    def _done(self) -> bool:
        return self.end_step is not None and self.sim.step_count >= self.end_step

    def _run_lockstep(self, executor):
        sim = self.sim
        publish_step = self._publish_step
        step = sim.step
        self._serve_at = time.monotonic()
        # the command subscription alone, waited on in C: an executor turn costs ~0.5 ms of
        # CPU, so the executor (parameter services) runs only every SERVE_PERIOD of wall time
        with SubscriptionWaitSet(self.context, [self.command_sub], []) as commands:
            while True:
                # Tick: drop commands that arrived before this tick state, then publish it.
                self._take_commands(discard=True)
                self._publish_tick()
                if self._done():
                    return
                torque = self._wait_for_command(executor, commands)
                sim.set_torque(torque)
                for _ in range(self.substeps - 1):
                    step()
                    publish_step()
                step()

    def _wait_for_command(self, executor, commands):
        """Block until a command arrives after the tick state (``commands``: a wait set on the
        command subscription), serving parameters every SERVE_PERIOD of wall time."""
        start = time.monotonic()
        republish_at = start + REPUBLISH_PERIOD
        timed_out = False
        while True:
            now = time.monotonic()
            if now >= self._serve_at:
                executor.spin_once(timeout_sec=0.0)  # may take a command too (its callback)
                self._serve_at = now + SERVE_PERIOD
            # one command at a time, as an executor callback would: a duplicate queued behind
            # the command stays there and is discarded at the next tick
            while not self._command_pending:
                got = take(self.command_sub, raw=False)
                if got is None:
                    break
                self._accept_command(got[0])
            if self._command_pending:
                break
            if now >= republish_at:
                self._publish_tick()
                republish_at = now + REPUBLISH_PERIOD
            if now - start >= self.lockstep_timeout:
                if not timed_out:
                    timed_out = True
                    self.lockstep_timeouts += 1
                if self.on_lockstep_timeout == "zero_torque":
                    self.get_logger().warn(
                        f"lockstep: no command for {self.lockstep_timeout:g} s at sim time "
                        f"{self.sim.step_count * self.dt_ns * 1e-9:.4f} s: running the next "
                        "control period with zero torque",
                        throttle_duration_sec=5.0,
                    )
                    return self._zero_torque
                self.get_logger().warn(
                    f"lockstep: waiting for a command on /effort_controller/commands for "
                    f"{now - start:.1f} s; sim time frozen at "
                    f"{self.sim.step_count * self.dt_ns * 1e-9:.4f} s",
                    throttle_duration_sec=5.0,
                )
                wait = republish_at - now
            else:
                wait = min(republish_at, start + self.lockstep_timeout) - now
            wait = min(wait, self._serve_at - now)
            commands.wait(int(max(wait, 0.0) * 1e9))
        self._command_pending = False
        return self._command_torque

    def _run_realtime(self, executor):
        sim = self.sim
        publish_step = self._publish_step
        step = sim.step
        substeps = self.substeps
        poll = max(1, int(round(self.integration_rate / REALTIME_COMMAND_RATE)))
        dt = self.dt_ns * 1e-9
        ref_wall = time.monotonic()
        ref_step = sim.step_count
        window_wall, window_step = ref_wall, ref_step
        behind = False
        while True:
            self._publish_tick()
            if self._done():
                return
            for i in range(substeps):
                if i % poll == 0:  # the newest command, once per driver period
                    self._take_commands(discard=False)
                    if self._command_pending:
                        sim.set_torque(self._command_torque)
                        self._command_pending = False
                step()
                if i < substeps - 1:
                    publish_step()  # the tick state is published at the top of the loop
            # pace: sleep (serving parameters) until the wall clock reaches the sim time
            now = time.monotonic()
            target = ref_wall + (sim.step_count - ref_step) * dt
            if target > now:
                while True:
                    executor.spin_once(timeout_sec=target - now)
                    now = time.monotonic()
                    if now >= target:
                        break
            else:
                behind = True
                if now - target > 0.1:
                    # cannot keep up: do not try to catch up in a burst later
                    ref_wall, ref_step = now, sim.step_count
                if sim.step_count % (substeps * 25) == 0:
                    executor.spin_once(timeout_sec=0.0)  # parameters at least 10 times a second
            if now - window_wall >= RTF_LOG_PERIOD:
                rtf = (sim.step_count - window_step) * dt / (now - window_wall)
                if behind:
                    self.get_logger().warn(
                        f"realtime: cannot keep up with {self.integration_rate:g} Hz; achieved "
                        f"real-time factor {rtf:.2f} over the last {now - window_wall:.1f} s"
                    )
                window_wall, window_step = now, sim.step_count
                behind = False

    def _run_hardware_loop(self, executor):
        """``stamp_clock: system``: like a ros2_control hardware loop at 1 kHz.  Each driver
        period j, at the wall time of t_j: publish the state of t_j (stamped with that system
        time), take the newest command, integrate to t_j+1 (the steps in between are published
        as they are computed, up to one period ahead of their time).  A loop that cannot keep up
        logs its real-time factor; its stamps then lag the system clock (they stay sim time
        apart, so the physics the controller sees stays consistent)."""
        sim = self.sim
        poll = max(1, int(round(self.integration_rate / REALTIME_COMMAND_RATE)))
        dt = self.dt_ns * 1e-9
        ref_wall, ref_step = time.monotonic(), sim.step_count
        self._stamp_offset_ns = time.time_ns() - sim.step_count * self.dt_ns
        window_wall, window_step, behind = ref_wall, ref_step, False
        while True:
            target = ref_wall + (sim.step_count - ref_step) * dt
            now = time.monotonic()
            while now < target:
                executor.spin_once(timeout_sec=target - now)
                now = time.monotonic()
            if now - target > 2 * REALTIME_COMMAND_RATE ** -1:
                behind = True
                if now - target > 0.1:  # do not catch up in a burst
                    ref_wall, ref_step = now, sim.step_count
            self._publish_step()  # the state of this driver period, on time
            if sim.step_count % self.substeps == 0:
                self._publish_driver_rate()
            if self._done():
                return
            self._take_commands(discard=False)
            if self._command_pending:
                sim.set_torque(self._command_torque)
                self._command_pending = False
            for i in range(poll):
                sim.step()
                if i < poll - 1:
                    self._publish_step()
            if now - window_wall >= RTF_LOG_PERIOD:
                rtf = (sim.step_count - window_step) * dt / (now - window_wall)
                if behind:
                    self.get_logger().warn(
                        f"realtime (system clock): cannot keep up with {self.integration_rate:g} Hz; "
                        f"achieved real-time factor {rtf:.2f} over the last {now - window_wall:.1f} s")
                window_wall, window_step, behind = now, sim.step_count, False
                executor.spin_once(timeout_sec=0.0)

    # ------------------------------------------------------------------ summary

    def summary(self) -> dict:
        wall = time.monotonic() - self.wall_start
        running_from = self.wall_first_command if self.mode == "lockstep" and self.wall_first_command else self.wall_start
        running = max(time.monotonic() - running_from, 1e-9)
        steps = self.sim.step_count
        sim_time = steps * self.dt_ns * 1e-9
        return {
            "steps": steps,
            "sim_time_s": sim_time,
            "wall_time_s": wall,
            "running_wall_time_s": running,
            "steps_per_s": steps / running,
            "real_time_factor": sim_time / running,
            "peak_contact_force_N": self.peak_force,
            "first_contact_time_s": self.first_contact_ns * 1e-9
            if self.first_contact_ns is not None
            else float("inf"),
            "commands": self.commands_received,
            "rejected_commands": self.commands_rejected,
            "discarded_commands": self.commands_discarded,
            "lockstep_timeouts": self.lockstep_timeouts,
        }

    def log_summary(self, logger=None):
        s = self.summary()
        fields = " ".join(
            f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in s.items()
        )
        (logger or self.get_logger()).info(f"summary {fields}")


def _quaternion_check(value):
    """Empty, or four finite numbers x, y, z, w of unit norm."""
    values = list(value)
    if not values:
        return None
    why = P.length(4, P.finite)(values)
    if why:
        return why
    norm = math.hypot(*values)  # no overflow for huge components
    return None if abs(norm - 1.0) <= 1e-6 else f"must be a unit quaternion (x, y, z, w), |q| = {norm:.6g}"


def _normal_check(value):
    """Empty, or three finite numbers, not all zero (normalised when used)."""
    values = list(value)
    if not values:
        return None
    why = P.length(3, P.in_range(-1e6, 1e6))(values)
    if why:
        return why
    return None if math.hypot(*values) > 1e-9 else "must not be the zero vector"


def _ignore_further_sigint():
    """rclpy's SIGINT handler shuts the context down *and* raises KeyboardInterrupt in the main
    thread; when the signal lands on a DDS thread the shutdown can be seen first and the
    pending KeyboardInterrupt would then fire inside destroy_node.  Ignoring SIGINT from here
    on drops it (SIGTERM and SIGKILL still work)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def main(args=None) -> int:
    try:
        rclpy.init(args=args)
    except Exception as exc:  # a params file rcl cannot parse, bad --ros-args
        print(f"{NODE_NAME}: error: {P._first_line(exc)}", file=sys.stderr)
        return 2
    node = None
    code = 0
    interrupted = False
    try:
        node = SimulatorNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        interrupted = True
        _ignore_further_sigint()
    except P.StartupError as exc:
        print(f"{NODE_NAME}: error: {exc}", file=sys.stderr)
        code = 2
    except Exception:
        if rclpy.ok():
            raise
        # the context was shut down (SIGINT/SIGTERM) while publishing: a normal stop
        interrupted = True
        _ignore_further_sigint()
    finally:
        if node is not None:
            node.destroy_node()
            if interrupted and node.wall_start is not None:
                # an interrupted run still reports what it simulated; the node's logger
                # would try /rosout on a context that is already shut down
                node.log_summary(rclpy.logging.get_logger(NODE_NAME))
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
