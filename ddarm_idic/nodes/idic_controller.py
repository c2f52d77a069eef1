"""idic_controller: the inertially decoupled impedance controller (IDIC) as a ROS 2 node.

A shell around :mod:`ddarm_idic.runtime` (the tick rule, latency compensation,
reference joining, watchdog, safe command, rate limit, gain staging and state
intake, each a ROS-free class with its own tests) and the core's
:class:`~ddarm_idic.core.controller.IdicController` (eqs. 5-19, 28-29).  This file
declares the parameters, converts messages to arrays, calls those pieces and
publishes.  Topics, parameters and rules: ``docs/nodes.md``; the lockstep protocol:
``docs/interfaces.md``; connecting a real arm: ``docs/real_arm.md``.

The control law is the read-only ``controller_law`` (one of the core's
:data:`~ddarm_idic.core.laws.LAWS`, IDIC by default); the deprecated ``weighting`` may
only restate its metric, or with ``idic`` select W = I (``identity_weighting``) as it
always did (:func:`ddarm_idic.runtime.law_choice.law_in_effect`).

Modes (read-only ``mode``):

* ``lockstep``: the package's lockstep simulator; one tick per tick state, its
  stamp is the tick time; the wrench with the same stamp is waited for.  A pure
  function of sim time: no wall-clock watchdog, timeout or re-send changes which
  torque is applied at which step.
* ``realtime`` (**real arms**, drivers publishing at or above ``control_rate``): a
  tick on the first state at or after each control-period boundary; the state is
  predicted to when its command will act (stamp + measured latency +
  ``command_delay``) and the reference sampled there; a stale input (missed driver
  periods) gets the safe command.
* ``timer``: drivers slower than the control rate; a ``control_rate`` timer on the
  node clock uses the newest state; the reference time is the node clock.

Inputs are raw (serialized) subscriptions: a state callback only peeks the header
stamp out of the CDR bytes; only the states a tick acts on are deserialized.  The
wrench has no callback (a tick takes the newest sample, rclpy-internal take).
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import tempfile
import time

import numpy as np
import pinocchio as pin
import rclpy
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.laws import LAW_DESCRIPTIONS
from ddarm_idic.core.kinematics import end_effector_pose, force_in_task_axes
from ddarm_idic.core.reference import ReferenceError, SampledReference
from ddarm_idic.ros.executors import make_executor
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.qos import COMMAND_WRITER_QOS, RECORD_QOS
from ddarm_idic.ros.rclpy_internal import TakeOnlySubscription
from ddarm_idic.ros.serialized import (
    effort_joint_state_template,
    float64_array_template,
    float64_template,
    vector3_stamped_template,
    wrench_template,
)
from ddarm_idic.runtime import tick_rules
from ddarm_idic.runtime import watchdog as W
from ddarm_idic.runtime.command_shaper import CommandShaper
from ddarm_idic.runtime.control_loop import ControlLoop
from ddarm_idic.runtime.gain_staging import GainStaging, gain_matrix, gains_with
from ddarm_idic.runtime.latency import LatencyEstimator, StatePredictor
from ddarm_idic.runtime.log_throttle import Throttle
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner, describe
from ddarm_idic.contract import topics as T
from ddarm_idic.contract.controller import MODEL_SOURCE, MODEL_SOURCES, controller_parameters
from ddarm_idic.runtime.law_choice import law_cross_check, law_in_effect, reachable_laws
from ddarm_idic.runtime.safe_command import SafeCommand
from ddarm_idic.runtime.state_intake import JointStateIntake, StatePeriod, peek_stamp_ns
from ddarm_idic.runtime.pose_reference import PoseReference, SampledRotation
from ddarm_idic.runtime.statistics import TickStatistics
from ddarm_idic.runtime.task_targets import joiner_dimension
from ddarm_idic.runtime.wrench_intake import WrenchIntake

NODE_NAME = "idic_controller"


#: Lockstep: while a tick waits for its wrench, the wrench reader is checked this often (wall).
WRENCH_POLL = 0.0005
#: Period (wall, steady clock) of the watchdog and graph checks.
WATCHDOG_PERIOD = 0.01
LOCKSTEP_WATCHDOG_PERIOD = 0.1  # s (steady clock): lockstep's watchdog only logs
#: Lockstep: a wait (for a state or a wrench) is reported after this much wall time.
LOCKSTEP_WAIT_WARNING = 2.0
#: Minimum interval (wall) between two log lines of the same kind.
LOG_INTERVAL = 1.0
#: A tick (state callback to command published) slower than this (s) is logged.
SLOW_TICK = 0.05
#: Realtime mode: between ticks, a state counts as alive at most once per this much stamp time.
ALIVE_STEP_NS = 1_000_000
#: Assumed integration step (ns) for the "minus half a step" tolerance of the lockstep rule.
INTEGRATION_STEP_NS = 40_000
#: | |q| - 1 | allowed for the unit quaternion R_d of a reference point.
QUATERNION_TOLERANCE = 1e-6


def reference_from_message(msg: MultiDOFJointTrajectory, arm, base_frame: str):
    """(start time ns, reference) of a /idic/reference message; ReferenceError if invalid.

    Every point needs transforms[0] (translation = p_d), velocities[0].linear (p_d') and
    accelerations[0].linear (p_d''); the task's position rows of them are used.  A task with
    orientation rows also reads transforms[0].rotation (R_d, a unit quaternion),
    velocities[0].angular (omega_d) and accelerations[0].angular (omega_d'), base frame: the
    reference is then a :class:`~ddarm_idic.runtime.pose_reference.PoseReference`, else a
    :class:`~ddarm_idic.core.reference.SampledReference`.  The frame must be the base frame
    (or empty).
    """
    frame = msg.header.frame_id
    if frame not in ("", base_frame):
        raise ReferenceError(f"frame_id '{frame}' is not the base frame '{base_frame}'")
    if not msg.points:
        raise ReferenceError("the trajectory has no points")
    count = len(msg.points)
    times = np.empty(count)
    xyz = np.empty((3, count, 3))
    orientation = arm.has_orientation
    if orientation:
        rotations = np.empty((count, 3, 3))
        angular = np.empty((2, count, 3))
    for i, point in enumerate(msg.points):
        if not point.transforms or not point.velocities or not point.accelerations:
            raise ReferenceError(
                f"point {i} needs transforms, velocities and accelerations "
                f"(has {len(point.transforms)}, {len(point.velocities)}, {len(point.accelerations)})"
            )
        times[i] = P.duration_to_ns(point.time_from_start) * 1e-9
        tr = point.transforms[0].translation
        v, a = point.velocities[0].linear, point.accelerations[0].linear
        xyz[0, i] = (tr.x, tr.y, tr.z)
        xyz[1, i] = (v.x, v.y, v.z)
        xyz[2, i] = (a.x, a.y, a.z)
        if orientation:
            rotations[i] = rotation_from_quaternion(point.transforms[0].rotation, i)
            w, dw = point.velocities[0].angular, point.accelerations[0].angular
            angular[0, i] = (w.x, w.y, w.z)
            angular[1, i] = (dw.x, dw.y, dw.z)
    axes = np.asarray(arm.position_axes)
    if not orientation:
        reference = SampledReference(times, xyz[0][:, axes], xyz[1][:, axes], xyz[2][:, axes])
        return P.stamp_to_ns(msg.header.stamp), reference
    position = (SampledReference(times, xyz[0][:, axes], xyz[1][:, axes], xyz[2][:, axes])
                if axes.size else None)
    reference = PoseReference(position, SampledRotation(times, rotations, angular[0], angular[1]), arm.m)
    return P.stamp_to_ns(msg.header.stamp), reference


def rotation_from_quaternion(q, index: int) -> np.ndarray:
    """R of the geometry_msgs/Quaternion ``q``; ReferenceError unless finite and of unit norm
    (within QUATERNION_TOLERANCE: (0, 0, 0, 0) is no rotation)."""
    values = np.array((q.x, q.y, q.z, q.w), dtype=float)
    norm = float(np.linalg.norm(values))
    if not np.all(np.isfinite(values)) or abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise ReferenceError(
            f"rotation of point {index} is not a unit quaternion (|q| = {norm:.6g}); a task with "
            "orientation rows needs R_d in transforms[0].rotation")
    return np.asarray(pin.Quaternion(values[3], values[0], values[1], values[2]).toRotationMatrix())


def load_model_one_line(load):
    """``load()``, with what the URDF parser prints on stderr folded into the one-line error.

    urdfdom reports XML errors on the C-level stderr; on failure that text (without its
    source-location lines) joins the StartupError message, on success it is passed on.
    """
    error = None
    with tempfile.TemporaryFile() as captured:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            arm = load()
        except P.StartupError as exc:
            error = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        text = captured.read().decode(errors="replace")
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if error is not None:
        detail = "; ".join(line for line in lines if not line.startswith("at line "))
        raise P.StartupError(f"{error} ({detail})" if detail else str(error))
    if text:
        sys.stderr.write(text)
    return arm


class IdicControllerNode(Node):
    """The idic_controller node; :meth:`setup` declares parameters and may raise StartupError."""

    def __init__(self, stop_requested=lambda: False):
        super().__init__(NODE_NAME)
        P.declare_use_sim_time(self, True)  # the simulator's clock unless told otherwise
        self._stop_requested = stop_requested

    # ------------------------------------------------------------------ set-up

    def setup(self):
        P.declare_model_parameters(self)
        model_source = self._declare(MODEL_SOURCE)
        if model_source not in MODEL_SOURCES:
            raise P.StartupError(f"invalid parameter model_source: must be one of {list(MODEL_SOURCES)}")
        if model_source == "robot_description":
            P.model_choice(self, urdf_from_topic=True)  # a contradiction is reported before waiting
            urdf = self._wait_for_robot_description()  # outside the capture: its log lines show
            loader = lambda: self._model_from_urdf(urdf)  # noqa: E731
        else:
            loader = lambda: P.load_model(self)  # noqa: E731
        self.arm = arm = load_model_one_line(loader)
        self.joints = joints = list(self.get_parameter("joints").value)
        order = P.joint_order(arm, joints)  # command[i] = tau[order[i]]
        m, n = arm.m, arm.n
        urdf_limits = arm.effort_limits[order]
        specs = controller_parameters(arm, joints, urdf_limits.tolist())
        self._staging = GainStaging()
        self._validation = P.ParameterValidation(
            self, {spec.name: spec.check for spec in specs if spec.check},
            cross_check=law_cross_check,
            on_applied=lambda ps: self._staging.stage({p.name: p.value for p in ps}),
        )
        v = {spec.name: self._declare(spec) for spec in specs}
        self._validation.validate_current()
        P.report_unknown_overrides(self)
        self._staging.take()  # the declared values are the initial state below

        self.base_frame, self.mode = v["base_frame"], v["mode"]
        # read-only; the deprecated weighting may only restate it (or, with idic, pick W = I)
        self.controller_law = v["controller_law"]
        law = law_in_effect(self.controller_law, v["weighting"])[0]  # validated: consistent
        self.period_ns = int(round(P.NS_PER_S / v["control_rate"]))
        model_order = lambda values: np.asarray(values, dtype=float)[np.argsort(order)]  # noqa: E731
        self._model_order = model_order
        try:
            self.controller = IdicController(
                arm,
                ImpedanceGains(alpha=v["alpha"], Bd=gain_matrix(v["Bd"], m)[0], Kd=gain_matrix(v["Kd"], m)[0],
                               beta_N=v["beta_N"], kappa=v["kappa"]),
                torque_limits=model_order(v["torque_limits"]), law=law,
                basis=v["null_basis"], objective=v["objective"],
            )
        except ValueError as exc:  # a law that cannot run this task or objective
            raise P.StartupError(f"controller_law: {exc}") from None
        self.joiner = ReferenceJoiner(joiner_dimension(arm), v["join_max_speed"], v["join_max_acceleration"],
                                      v["join_position_tolerance"], v["join_velocity_tolerance"])
        self.shaper = CommandShaper(order, self.period_ns * 1e-9, v["torque_rate_limit"])
        self.safe = SafeCommand(arm, v["safe_command"], model_order(v["hold_damping"]),
                                model_order(v["torque_limits"]))
        self.loop = ControlLoop(arm, self.controller, self.joiner, self.shaper, self.safe,
                                StatePredictor(arm))
        self.intake = JointStateIntake(joints, order, n)
        self.wrench = WrenchIntake(arm, v["ft_sign"], v["ft_bias"])
        self.watchdog = W.StaleWatchdog(v["stale_periods"], v["stale_timeout_min"])
        self.latency = LatencyEstimator()
        self.state_period = StatePeriod()
        self.stats = TickStatistics()
        self.use_force_feedback = v["use_force_feedback"]
        self.latency_compensation = v["latency_compensation"]
        self.command_delay_ns = int(round(v["command_delay"] * 1e9))
        self._update_wrench_age()
        if self.mode == "lockstep":
            self.rule = tick_rules.LockstepTickRule(self.period_ns, INTEGRATION_STEP_NS)
        elif self.mode == "realtime":
            self.rule = tick_rules.PeriodCrossingTickRule(self.period_ns)
        else:
            self.rule = None

        self._log = Throttle(self.get_logger(), LOG_INTERVAL)
        self._zero_m = np.zeros(m)
        self._q = self._dq = None  # last valid state (model order)
        self._state_stamp = None  # stamp of the newest state received
        self._taken_stamp = None  # timer mode: stamp of the state last taken
        self._wrench_raw, self._wrench_stamp = None, None
        self._pending = None  # lockstep tick waiting for its wrench: (q, dq, stamp, arrival, wall)
        # lockstep with wait_for_reference: no tick before the first valid reference; the newest
        # state meanwhile (raw, stamp, arrival) is computed when the reference arrives
        self._reference_wait = bool(v["wait_for_reference"]) and self.mode == "lockstep"
        self._held_state, self._held_since = None, None
        self._cached = None  # lockstep: the last tick's command, for re-sends
        self._last_state_wall = None  # lockstep: wall time of the newest state (warnings only)
        self._wrench_publishers = 0
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        self._input_valid = False  # the last state validated was valid
        self._alive_stamp = -(1 << 62)  # stamp of the last state that counted as alive

        if v["weighting"]:
            self._warn_weighting_deprecated(v["weighting"])
        self._warm_up()
        self._make_interfaces(v["input_reliability"])
        self.get_logger().info(
            f"IDIC controller ready: mode {self.mode}, {v['control_rate']:g} Hz, law {law} "
            f"({LAW_DESCRIPTIONS[law]}), joints {joints}, task rows {arm.task_axes.tolist()} "
            f"(m={m}, n={n}, r={arm.r}), objective {v['objective']}, {v['null_basis']} null basis, safe command "
            f"{v['safe_command']}; "
            + ("no tick before /idic/reference arrives (wait_for_reference)" if self._reference_wait
               else "holding the end-effector until a reference arrives")
        )

    def _declare(self, spec):
        """Declare one parameter of :func:`controller_parameters` with its descriptor."""
        return P.declare_spec(self, spec)

    def _wait_for_robot_description(self) -> str:
        """The URDF XML from ``robot_description`` (waits for it; Ctrl-C stops the wait)."""
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        received = []
        sub = self.create_subscription(String, T.ROBOT_DESCRIPTION.name, received.append, latched)
        topic = sub.topic_name
        executor = SingleThreadedExecutor(context=self.context)
        executor.add_node(self)
        start = time.monotonic()
        reported = start
        try:
            while not received:
                if not self.context.ok() or self._stop_requested():
                    raise ExternalShutdownException()
                executor.spin_once(timeout_sec=0.1)
                if not received and time.monotonic() - reported >= 5.0:
                    reported = time.monotonic()
                    self.get_logger().info(
                        f"waiting {reported - start:.0f} s for the URDF on {topic} "
                        "(std_msgs/String, transient local)")
        finally:
            executor.remove_node(self)
            self.destroy_subscription(sub)
        self.get_logger().info(f"arm model from {topic} ({len(received[-1].data)} characters)")
        return received[-1].data

    def _model_from_urdf(self, xml: str):
        with tempfile.NamedTemporaryFile("w", suffix=".urdf") as urdf:
            urdf.write(xml)
            urdf.flush()
            try:
                arm = P.load_model(self, urdf_path=urdf.name)
            except P.StartupError as exc:
                text = str(exc).replace(f"URDF file '{urdf.name}'", "the URDF")
                raise P.StartupError(f"robot_description: {text.replace(urdf.name, 'the URDF')}") from None
        return arm

    def _warn_weighting_deprecated(self, weighting):
        law = law_in_effect(self.controller_law, weighting)[0]
        self.get_logger().warn(
            f"weighting '{weighting}' is deprecated: use controller_law (read-only) to choose the "
            f"law; running {law} (controller_law {self.controller_law})")

    def _warm_up(self):
        """Run the tick once per path before the first state, so the first real tick is not slow:
        the law's (compiled kernels loaded or compiled, first-call costs paid) and those of the
        laws the deprecated ``weighting`` may switch to at runtime."""
        arm, controller = self.arm, self.controller
        rng = np.random.default_rng(0)
        q = 0.5 + rng.uniform(-1.0, 1.0, arm.n)  # bent, away from the stretched-out singularity
        p, R = end_effector_pose(arm, q)
        reference = TaskReference(p[arm.position_axes], self._zero_m, self._zero_m,
                                  R if arm.has_orientation else None)
        law = controller.law
        try:
            for other in reachable_laws(self.controller_law):
                controller.law = other
                for secondary in (True, False):
                    controller.compute(q, rng.normal(size=arm.n), self._zero_m, reference, secondary)
            force_in_task_axes(arm, q, arm.ee_frame_id, (1.0, 0.0, 0.0))
            self.loop.predictor.predict(q, q, q, self._zero_m + 1.0, 1e-3)
            self.safe.torque(q, q, 0.0)
        except Exception as exc:  # a warm-up problem must not stop the node; ticks report their own
            self.get_logger().warn(f"warm-up tick failed: {exc}")
        finally:
            controller.law = law
            controller.reset()

    def _make_interfaces(self, reliability):
        if reliability == "auto":
            # lockstep: a tick state must not be lost; real time: the newest state, never a
            # reliable writer's backlog of old ones re-sent to a reader that lagged
            reliability = "reliable" if self.mode == "lockstep" else "best_effort"
        inputs = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1,
            reliability=ReliabilityPolicy.RELIABLE if reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT,
        )
        latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._wrench_sub = TakeOnlySubscription(self, WrenchStamped, T.WRENCH.name, inputs)
        if self.mode == "timer":  # the timer takes the newest state itself: no callback per message
            self._state_sub = TakeOnlySubscription(self, JointState, T.JOINT_STATES.name, inputs)
        else:
            self._state_sub = self.create_subscription(
                JointState, T.JOINT_STATES.name, self._guarded(self._on_state), inputs, raw=True)
        self.create_subscription(MultiDOFJointTrajectory, T.REFERENCE.name,
                                 self._guarded(self._on_reference), latched)
        self.create_service(Trigger, "~/zero_ft_sensor", self._on_zero_ft_sensor)
        pub = self.create_publisher
        # the command a driver acts on: volatile, a driver that joins late must never get old ones
        self._cmd_pub = pub(Float64MultiArray, T.COMMANDS.name, COMMAND_WRITER_QOS)
        # The record of the run (the stamped command copy and the diagnostics) keeps its last
        # ticks for late readers (ddarm_idic/ros/qos.py): with a volatile writer a fast lockstep
        # run lost its first 0.7-2 s in a recorder that discovery matched after the first ticks.
        self._cmd_stamped_pub = pub(JointState, T.COMMAND.name, RECORD_QOS)
        self._error_pub = pub(Vector3Stamped, T.TASK_ERROR.name, RECORD_QOS)
        # only a task with orientation rows has an orientation error
        self._orientation_error_pub = (pub(Vector3Stamped, T.ORIENTATION_ERROR.name, RECORD_QOS)
                                       if self.arm.has_orientation else None)
        self._null_pub = pub(Float64MultiArray, T.NULL_VELOCITY.name, RECORD_QOS)
        self._null_ref_pub = pub(Float64MultiArray, T.NULL_VELOCITY_REFERENCE.name, RECORD_QOS)
        self._manip_pub = pub(Float64, T.MANIPULABILITY.name, RECORD_QOS)
        self._force_pub = pub(WrenchStamped, T.CONTACT_FORCE.name, RECORD_QOS)
        # every tick's messages serialized once, values and stamps patched in place and the bytes
        # published (ddarm_idic/ros/serialized.py): half the CPU of publishing message objects
        n, r = len(self.joints), self.arm.r
        self._cmd_out = float64_array_template(n)
        self._cmd_stamped_out = effort_joint_state_template(self.joints)
        self._error_out = vector3_stamped_template(self.base_frame)
        self._orientation_error_out = vector3_stamped_template(self.base_frame)
        self._null_out, self._null_ref_out = float64_array_template(r), float64_array_template(r)
        self._manip_out = float64_template()
        self._force_out = wrench_template(self.base_frame)
        self._error6, self._force6 = np.zeros(6), np.zeros(6)  # rows outside the task stay 0
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # lockstep: the watchdog only logs (waits are for sim time, never acted on): 10 Hz is
        # plenty, and each wake-up of the process costs CPU; real time: stale inputs within 10 ms
        watchdog_period = LOCKSTEP_WATCHDOG_PERIOD if self.mode == "lockstep" else WATCHDOG_PERIOD
        self.create_timer(watchdog_period, self._guarded(self._on_watchdog), clock=steady)
        self._wrench_retry = self.create_timer(WRENCH_POLL, self._guarded(self._on_wrench_retry),
                                               clock=steady, autostart=False)
        if self.mode == "timer":
            self.create_timer(self.period_ns * 1e-9, self._guarded(self._on_timer))

    def _guarded(self, callback):
        """``callback``, quiet when the context is shut down while it runs (an external
        shutdown): the rcl context turns invalid before rclpy's ``ok()`` says so."""
        def run(*args):
            if not self.context.ok():
                return
            try:
                callback(*args)
            except KeyboardInterrupt:
                return  # the context is shutting down: the spin loop ends by itself
            except Exception as exc:
                text = str(exc)
                if self.context.ok() and "context is invalid" not in text and "destruction was requested" not in text:
                    raise
        return run

    # ------------------------------------------------------------------ parameters

    def _apply_staged(self):
        staged = self._staging.take()
        if not staged:
            return
        m = self.arm.m
        ctl = self.controller
        if staged.keys() & {"alpha", "Bd", "Kd", "beta_N", "kappa"}:
            ctl.gains = gains_with(ctl.gains, staged, m)
        setters = {
            "weighting": self._set_weighting,
            "torque_limits": self._set_torque_limits,
            "use_force_feedback": lambda v: setattr(self, "use_force_feedback", v),
            "torque_rate_limit": lambda v: setattr(self.shaper, "rate_limit", v),
            "latency_compensation": lambda v: setattr(self, "latency_compensation", v),
            "command_delay": lambda v: setattr(self, "command_delay_ns", int(round(v * 1e9))),
            "stale_periods": lambda v: setattr(self.watchdog, "stale_periods", v),
            "stale_timeout_min": lambda v: setattr(self.watchdog, "floor_s", v),
            "safe_command": self.safe.set_kind,
            "hold_damping": lambda v: setattr(self.safe, "damping", self._model_order(v)),
            "join_max_speed": lambda v: setattr(self.joiner, "max_speed", v),
            "join_max_acceleration": lambda v: setattr(self.joiner, "max_acceleration", v),
            "join_position_tolerance": lambda v: setattr(self.joiner, "position_tolerance", v),
            "join_velocity_tolerance": lambda v: setattr(self.joiner, "velocity_tolerance", v),
            "ft_sign": self.wrench.set_sign,
            "ft_bias": self.wrench.set_bias,
        }
        for name, value in staged.items():
            if name in setters:
                setters[name](value)
        self._update_wrench_age()
        self.get_logger().info(f"applied {sorted(staged)}")

    def _set_weighting(self, value):
        """The deprecated runtime switch (validated against controller_law by the cross check)."""
        law = law_in_effect(self.controller_law, value)[0]
        if value:
            self._warn_weighting_deprecated(value)
        if law != self.controller.law:
            self.controller.law = law
            self.get_logger().info(f"law now {law} ({LAW_DESCRIPTIONS[law]})")

    def _set_torque_limits(self, value):
        limits = self._model_order(value)
        self.controller.torque_limits = limits
        self.safe.torque_limits = limits

    def _update_wrench_age(self):
        """The oldest wrench (stamp age) a tick uses: the stale timeout of the tick period."""
        self.wrench.max_age_ns = int(W.stale_timeout_s(
            self.period_ns, self.watchdog.stale_periods, self.watchdog.floor_s) * 1e9)

    # ------------------------------------------------------------------ inputs

    def _watch_time(self) -> float:
        """The watchdog's clock (s): steady wall time on a real arm; with use_sim_time the node
        clock, so that a simulator that stalls (its time stands still) is not stale."""
        if self._sim_time:
            return self.get_clock().now().nanoseconds * 1e-9
        return time.monotonic()

    def _stamp_of(self, raw, msg_type):
        stamp = peek_stamp_ns(raw)
        if stamp is not None:
            return stamp
        try:
            return P.stamp_to_ns(deserialize_message(raw, msg_type).header.stamp)
        except Exception as exc:  # not a valid serialized message
            self._log(f"bad-{msg_type.__name__}", "warn", f"rejected a {msg_type.__name__}: {exc}")
            return None

    def _accept_state(self, raw):
        """(q, dq) in model order from a serialized JointState, or None (rejected and logged)."""
        try:
            msg = deserialize_message(raw, JointState)
        except Exception as exc:
            self._log("state-deserialize", "warn", f"rejected JointState: not a valid JointState ({exc})")
            return None
        state, why = self.intake.accept(msg.name, msg.position, msg.velocity)
        self._input_valid = why is None
        if why is not None:
            self._log(f"state-{why.kind}", "warn",
                      f"rejected JointState: {why.why}; keeping the last valid state")
            return None
        self._q, self._dq = state
        self._last_state_wall = time.monotonic()
        if self.mode != "lockstep" and self.watchdog.alive(self._watch_time()):
            self.joiner.resume(after_stale=True)
            self.state_period.reset()  # the silence was not a driver period
            self.get_logger().info("valid JointState again: control resumed")
        return state

    def _poll_wrench(self):
        """Take the newest wrench sample (if any came since the last look) and peek its stamp."""
        raw = self._wrench_sub.take_newest()
        if raw is not None:
            stamp = self._stamp_of(raw, WrenchStamped)
            if stamp is not None:
                self._wrench_raw, self._wrench_stamp = raw, stamp

    def _force(self, raw, q, tick_ns):
        """f (base frame, task axes) from a serialized WrenchStamped at configuration q."""
        try:
            msg = deserialize_message(raw, WrenchStamped)
        except Exception as exc:
            self._log("wrench-deserialize", "warn", f"rejected WrenchStamped: not valid ({exc}); f = 0")
            return self._zero_m
        fv, tv = msg.wrench.force, msg.wrench.torque
        f, why = self.wrench.force(msg.header.frame_id, (fv.x, fv.y, fv.z), (tv.x, tv.y, tv.z),
                                   P.stamp_to_ns(msg.header.stamp), q, tick_ns)
        if why is not None:
            self._log(f"wrench-{why.kind}", "warn", why.why)
        return f

    def _on_reference(self, msg):
        try:
            start, reference = reference_from_message(msg, self.arm, self.base_frame)
            if reference.m != self.arm.m:
                raise ReferenceError(f"reference has {reference.m} coordinates, the task {self.arm.m}")
        except ReferenceError as exc:
            kind = "reference-" + " ".join(str(exc).split()[:2])  # one throttle per kind of fault
            self._log(kind, "error", f"rejected /idic/reference: {exc}; keeping the previous reference")
            return
        self.loop.targets.set_reference(reference, start)
        self.get_logger().info(
            f"reference: {len(reference.times)} points over {reference.duration:.3f} s, "
            f"start time {start * 1e-9:.6f} s")
        if self._reference_wait:
            # the state that waited for the path (the simulator does not move meanwhile) ticks now
            self._reference_wait = False
            held, self._held_state = self._held_state, None
            if held is not None:
                self._lockstep_state(*held)

    def _on_zero_ft_sensor(self, request, response):
        """~/zero_ft_sensor: the mean of the recent valid wrenches becomes ft_bias."""
        bias, frame, count = self.wrench.bias_from_recent()
        if bias is None:
            response.success, response.message = False, f"not zeroed: {frame}"
            return response
        result = self.set_parameters([rclpy.parameter.Parameter("ft_bias", value=[float(b) for b in bias])])[0]
        response.success = result.successful
        response.message = (
            f"ft_bias = {np.round(bias, 6).tolist()} (fx fy fz tx ty tz in '{frame}', mean of the "
            f"last {count} wrenches); applied at the next tick" if result.successful else result.reason)
        self.get_logger().info(f"~/zero_ft_sensor: {response.message}")
        return response

    # ------------------------------------------------------------------ ticks

    def _on_state(self, raw):
        arrival = time.perf_counter()
        self.stats.states += 1
        stamp = self._stamp_of(raw, JointState)
        if stamp is None:
            return
        self._state_stamp = stamp
        if self.mode == "lockstep":
            self._last_state_wall = time.monotonic()  # for a warning only
            self._lockstep_state(raw, stamp, arrival)
        else:
            self._realtime_state(raw, stamp, arrival)

    def _lockstep_state(self, raw, stamp, arrival):
        if self._reference_wait:  # wait_for_reference: the first tick needs the path
            if self._held_state is None:
                self._held_since = time.monotonic()
            self._held_state = (raw, stamp, arrival)
            return
        rule = self.rule
        decision = rule.decide(stamp)
        if decision == tick_rules.IGNORE:
            return
        if decision == tick_rules.RESEND:
            if self._cached is not None:
                out = self._cmd_out  # the command again, not its record /idic/command
                out.fields[0][:] = self._cached
                self._cmd_pub.handle.publish_raw(out.buffer)
                rule.resent(self._cmd_pub.get_subscription_count() > 0)
            return
        state = self._accept_state(raw)
        if state is None:
            return
        if decision == tick_rules.RESTART:
            self._restart(f"state time went back ({rule.last * 1e-9:.6f} s -> {stamp * 1e-9:.6f} s)")
        elif rule.last is not None and stamp - rule.last > self.wrench.max_age_ns:
            # a gap in sim time (a simulator that ran periods without us): the arm moved on
            self.joiner.resume(after_stale=True)
            self.get_logger().warn(f"no tick for {(stamp - rule.last) * 1e-9:.3f} s of state time")
        self._cancel_pending()
        if self.use_force_feedback and self._wrench_sub.get_publisher_count() > 0:
            self._poll_wrench()
            if self._wrench_stamp is None or self._wrench_stamp < stamp:
                # published before the state, on another topic: it may still be on its way
                self._pending = (state[0], state[1], stamp, arrival, time.monotonic())
                rule.wait(stamp)
                self.stats.wrench_waits += 1
                self._wrench_retry.reset()
                return
            wrench = self._wrench_raw
        else:
            wrench = None
        self._tick(state[0], state[1], stamp, wrench, arrival)

    def _on_wrench_retry(self):
        """Lockstep: the tick waits for the wrench with its stamp for as long as a publisher exists."""
        pending = self._pending
        if pending is None:
            self._wrench_retry.cancel()
            return
        q, dq, stamp, arrival, since = pending
        self._poll_wrench()
        if self._wrench_stamp is not None and self._wrench_stamp >= stamp:
            if self._wrench_stamp > stamp:
                self._log("wrench-late", "warn", (
                    f"no wrench stamped {stamp * 1e-9:.6f} s arrived before one stamped "
                    f"{self._wrench_stamp * 1e-9:.6f} s; using the newer one"))
            wrench = self._wrench_raw
        elif self._wrench_sub.get_publisher_count() == 0:
            self._log("wrench-gone", "warn",
                      f"the wrench publisher is gone while the tick at {stamp * 1e-9:.6f} s waited "
                      "for its WrenchStamped: f = 0")
            wrench = None
        else:
            waited = time.monotonic() - since
            if waited >= LOCKSTEP_WAIT_WARNING:
                self._log("wrench-wait", "warn", (
                    f"the tick at {stamp * 1e-9:.6f} s has waited {waited:.1f} s (wall) for its "
                    "WrenchStamped; still waiting (lockstep never gives up on a live publisher)"))
            return
        self._cancel_pending()
        self._tick(q, dq, stamp, wrench, arrival)

    def _cancel_pending(self):
        if self._pending is not None:
            self._pending = None
            self._wrench_retry.cancel()

    def _realtime_state(self, raw, stamp, arrival):
        period, rule = self.state_period, self.rule
        period.count(stamp)
        tolerance = (period.period_ns or 0) // 2
        decision = rule.decide(stamp, tolerance)
        if decision == tick_rules.IGNORE:
            if self._input_valid and not self.watchdog.stale and stamp - self._alive_stamp >= ALIVE_STEP_NS:
                # the driver is alive (only tick states are validated; its last one was valid):
                # a controller that lags behind its states is not misled into a stale period
                self._alive_stamp = stamp
                self.watchdog.last_alive = self._watch_time()
            return
        state = self._accept_state(raw)
        if state is None:
            return
        restart = decision == tick_rules.RESTART
        if restart:
            self._restart(f"state time went back ({rule.last * 1e-9:.6f} s -> {stamp * 1e-9:.6f} s)")
        period.update(stamp)
        rule.done(stamp, tolerance, restart)
        wrench = None
        if self.use_force_feedback:
            self._poll_wrench()
            wrench = self._wrench_raw
        horizon = (self.latency.horizon_ns(self.command_delay_ns, self.period_ns)
                   if self.latency_compensation else 0)
        self._tick(state[0], state[1], stamp, wrench, arrival, horizon)

    def _take_timer_state(self):
        """Timer mode: the newest state in the reader, validated (it counts as alive)."""
        raw = self._state_sub.take_newest()
        if raw is None:
            return
        stamp = self._stamp_of(raw, JointState)
        # a state re-sent with an old stamp is not fresh: it does not count as alive
        if stamp is not None and stamp != self._taken_stamp:
            self._taken_stamp = self._state_stamp = stamp
            self.stats.states += 1
            if self._accept_state(raw) is not None:
                self.state_period.count(stamp)
                self.state_period.update(stamp)

    def _on_timer(self):
        self._take_timer_state()
        if self._q is None or self.watchdog.stale:
            return
        wrench = None
        if self.use_force_feedback:
            self._poll_wrench()
            wrench = self._wrench_raw
        self._tick(self._q, self._dq, self.get_clock().now().nanoseconds, wrench, time.perf_counter())

    def _restart(self, why):
        """A new tick sequence (a restarted driver): forget what belonged to the old one."""
        self.get_logger().info(f"{why}: restarting the tick sequence")
        self.joiner.resume(after_stale=False)
        self.controller.reset()
        self.latency.reset()
        self.state_period.reset()
        self.shaper.last[:] = 0.0

    def _tick(self, q, dq, stamp, wrench, arrival, horizon=0):
        self._apply_staged()
        f = self._force(wrench, q, stamp) if wrench is not None else self._zero_m
        result = self.loop.tick(q, dq, f, stamp, horizon)
        self._publish_command(result.command, stamp)
        latency = None
        if self.mode == "lockstep":
            self._cached = result.command
            self.rule.done(stamp, self._cmd_pub.get_subscription_count() > 0)
        elif not self._sim_time:  # on /clock (one message per tick) a latency is not measurable
            latency = self.get_clock().now().nanoseconds - self._state_stamp_of(stamp)
            self._record_latency(latency)
        if result.out is not None:
            self._publish_outputs(result, stamp)
        if result.event is not None:
            self.stats.joins += result.event.plan is not None
            self.get_logger().info(describe(result.event))
        if result.failure is not None:
            self.stats.safe_commands += 1
            self._log(result.failure.split()[0], "error",
                      f"{result.failure}: commanding the safe command ({self.safe.kind})")
        took = time.perf_counter() - arrival
        self.stats.tick(took, latency)
        if took > SLOW_TICK:
            self._log("slow", "warn", f"tick at {stamp * 1e-9:.6f} s took {took * 1e3:.1f} ms")

    def _record_latency(self, latency):
        est = self.latency
        before = est.clock_mismatch
        est.record(latency)
        if est.clock_mismatch != before:
            if est.clock_mismatch:
                self.get_logger().warn(
                    f"state stamps are {latency * 1e-6:.1f} ms from this node's clock: not a latency "
                    "(clocks not synchronised? a driver lagging its own clock?); latency compensation "
                    "uses command_delay only")
            else:
                self.get_logger().info("state stamps on this node's clock again: latency measured")

    def _state_stamp_of(self, tick_stamp):
        """The stamp of the state a tick used (timer mode: the newest state, not the tick time)."""
        return self._taken_stamp if self.mode == "timer" else tick_stamp

    def _publish_command(self, command, stamp):
        out = self._cmd_out
        out.fields[0][:] = command
        self._cmd_pub.handle.publish_raw(out.buffer)
        out = self._cmd_stamped_out
        out.fields[0][:] = command
        out.set_stamp(*divmod(int(stamp), P.NS_PER_S))
        self._cmd_stamped_pub.handle.publish_raw(out.buffer)

    def _publish_outputs(self, result, stamp):
        out, axes = result.out, self.arm.task_axes
        # twist rows 0-2: the position error / the force; rows 3-5: the orientation error
        # (rotation vector, rad) / the moment; rows outside the task stay 0
        error, force = self._error6, self._force6
        error[axes] = result.error
        force[axes] = out.f
        sec, nanosec = divmod(int(stamp), P.NS_PER_S)
        msg = self._error_out
        msg.fields[0][:] = error[:3]
        msg.set_stamp(sec, nanosec)
        self._error_pub.handle.publish_raw(msg.buffer)
        if self._orientation_error_pub is not None:
            msg = self._orientation_error_out
            msg.fields[0][:] = error[3:]
            msg.set_stamp(sec, nanosec)
            self._orientation_error_pub.handle.publish_raw(msg.buffer)
        self._null_out.fields[0][:] = out.dx_N
        self._null_pub.handle.publish_raw(self._null_out.buffer)
        self._null_ref_out.fields[0][:] = out.dx_Nd
        self._null_ref_pub.handle.publish_raw(self._null_ref_out.buffer)
        self._manip_out.fields[0][0] = out.manipulability
        self._manip_pub.handle.publish_raw(self._manip_out.buffer)
        msg = self._force_out
        msg.fields[0][:] = force[:3]
        msg.fields[1][:] = force[3:]
        msg.set_stamp(sec, nanosec)
        self._force_pub.handle.publish_raw(msg.buffer)

    # ------------------------------------------------------------------ watchdog

    def _on_watchdog(self):
        publishers = self._wrench_sub.get_publisher_count()
        if publishers != self._wrench_publishers:
            self._wrench_publishers = publishers
            self.get_logger().info(
                f"{publishers} publisher(s) on {self._wrench_sub.topic_name}"
                + (": lockstep ticks wait for the wrench with their stamp"
                   if publishers and self.mode == "lockstep" and self.use_force_feedback else ""))
        wall = time.monotonic()
        if self._held_state is not None and wall - self._held_since >= LOCKSTEP_WAIT_WARNING:
            self._log("reference-wait", "warn", (
                f"the first tick (state at {self._held_state[1] * 1e-9:.6f} s) has waited "
                f"{wall - self._held_since:.1f} s (wall) for /idic/reference (wait_for_reference); "
                "still waiting"))
        if self._last_state_wall is not None and wall - self._last_state_wall >= LOCKSTEP_WAIT_WARNING:
            if self.mode == "lockstep" or self._sim_time:
                # sim time: a paused (or dead) simulator is not a fault, its time does not move
                # and nothing measured on the wall clock may change the run: warn only
                self._log("sim-time-quiet", "warn", (
                    f"no JointState for {wall - self._last_state_wall:.1f} s (wall); on sim time "
                    "the arm waits with the simulator, nothing is commanded"))
        if self.mode == "lockstep":
            return
        if self.mode == "timer":
            self._take_timer_state()  # a state waiting in the reader is not a stale input
        now = self._watch_time()
        status = self.watchdog.check(now, self.state_period.period_ns)
        if status not in (W.STALE, W.STILL_STALE):
            return
        self._apply_staged()
        elapsed = self.watchdog.silence_s(now)
        if status == W.STALE:
            self._log("stale", "warn", (
                f"no valid JointState for {elapsed:.3f} s (stale timeout "
                f"{self.watchdog.timeout_s(self.state_period.period_ns):.3f} s): commanding the safe "
                f"command ({self.safe.kind})"))
        # every check while stale: drivers that time out a command need it repeated
        command = self.shaper.safe(self.safe.torque(self._q, self._dq, elapsed))
        self._publish_command(command, self.get_clock().now().nanoseconds)
        self.stats.safe_commands += 1

    def last_command(self):
        """On Ctrl-C / SIGTERM: a real-time controller's last command is the safe one (the driver
        keeps applying the last command it got); lockstep sends nothing (the simulator waits)."""
        if self.mode == "lockstep" or self._q is None:
            return
        self._apply_staged()
        elapsed = self.watchdog.silence_s(self._watch_time())
        command = self.shaper.safe(self.safe.torque(self._q, self._dq, elapsed))
        self._publish_command(command, self.get_clock().now().nanoseconds)
        self.stats.safe_commands += 1
        self.get_logger().info(f"stopping: the last command is the safe command ({self.safe.kind})")

    def destroy_node(self):
        for name in ("_wrench_sub", "_state_sub"):
            reader = getattr(self, name, None)
            if isinstance(reader, TakeOnlySubscription):
                reader.destroy()
        return super().destroy_node()


def main(args=None):
    # Ctrl-C and SIGTERM only set a flag (rclpy's own handlers would shut the context down at
    # once and raise KeyboardInterrupt wherever the main thread is, inside a callback too): the
    # spin loop ends, and with the context still valid a real-time controller sends the safe
    # command as its last one (a JointGroupEffortController keeps applying the last command).
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = IdicControllerNode(stop_requested=lambda: bool(stop))
        node.setup()
        executor = make_executor()
        executor.add_node(node)
        # everything allocated so far (models, messages, compiled kernels) leaves the garbage
        # collector's view: its full passes over them were pauses of tens of ms between ticks
        gc.freeze()
        # Not spin(): EventsExecutor.spin() of the 7.1.6 wheels busy-waits (~75 % of a core when
        # idle) and ignores SIGINT.  Not spin_once() in a loop either: one Python round trip per
        # message.  spin_until_future_complete on a future that never completes, with a timeout,
        # stays in the executor between messages, idles at ~0 % and returns to see the flag.
        never = Future()
        while rclpy.ok() and not stop:
            executor.spin_until_future_complete(never, timeout_sec=0.1)
        if stop:
            node.last_command()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except P.StartupError as exc:
        print(f"[{NODE_NAME}] error: {exc}", file=sys.stderr, flush=True)
        return 2
    finally:
        if node is not None:
            if hasattr(node, "stats"):
                print(f"[{NODE_NAME}] {node.stats.summary()}", file=sys.stderr, flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
