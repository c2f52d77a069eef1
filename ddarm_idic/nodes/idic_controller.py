"""idic_controller: the inertially decoupled impedance controller (IDIC) as a ROS 2 node.

A shell: it declares the parameters, converts messages (``ros/conversions.py``) and hands the
rest to the ROS-free runtime: :class:`~ddarm_idic.runtime.controller_runtime.ControllerRuntime`
(the pieces, what a tick does) and the mode's scheduler (``runtime/scheduler.py``: which state
becomes a tick when), which publishes through ``ros/controller_port.py``.  Topics, parameters,
modes and rules: ``docs/nodes.md``; the lockstep protocol: ``docs/interfaces.md``; a real arm:
``docs/real_arm.md``.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import tempfile
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.laws import LAW_DESCRIPTIONS
from ddarm_idic.core.reference import ReferenceError
from ddarm_idic.ros.controller_port import ControllerPort
from ddarm_idic.ros.conversions import reference_from_message
from ddarm_idic.ros.executors import make_executor
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.qos import COMMAND_WRITER_QOS, RECORD_QOS
from ddarm_idic.ros.rclpy_internal import TakeOnlySubscription
from ddarm_idic.ros.target_inputs import TARGET_QOS, TargetInputs
from ddarm_idic.runtime.controller_runtime import ControllerRuntime, LawUnavailable
from ddarm_idic.runtime.gain_staging import GainStaging
from ddarm_idic.contract import topics as T
from ddarm_idic.contract.controller import MODEL_SOURCE, MODEL_SOURCES, controller_parameters
from ddarm_idic.runtime.law_choice import law_cross_check, law_in_effect
from ddarm_idic.runtime.scheduler import WRENCH_POLL, make_scheduler

NODE_NAME = "idic_controller"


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
        try:
            self.runtime = rt = ControllerRuntime(
                arm, joints, order, v, law, self.controller_law, self.period_ns,
                self.get_logger(), self._staging)
        except LawUnavailable as exc:  # a law that cannot run this task or objective
            raise P.StartupError(str(exc)) from None
        self.port = ControllerPort(self, rt.log)
        sim_time = bool(self.get_parameter("use_sim_time").value)
        self.scheduler = make_scheduler(self.mode, rt, self.port, sim_time,
                                        v["wait_for_reference"])

        if v["weighting"]:
            rt.warn_weighting_deprecated(v["weighting"])
        rt.warm_up()
        self._make_interfaces(v["input_reliability"])
        self.get_logger().info(
            f"IDIC controller ready: mode {self.mode}, {v['control_rate']:g} Hz, law {law} "
            f"({LAW_DESCRIPTIONS[law]}), joints {joints}, task rows {arm.task_axes.tolist()} "
            f"(m={m}, n={n}, r={arm.r}), objective {v['objective']}, {v['null_basis']} null basis, safe command "
            f"{v['safe_command']}; "
            + ("no tick before /idic/reference arrives (wait_for_reference)"
               if self.scheduler.reference_wait
               else "holding the end-effector until a reference arrives")
        )
        self.port.publish_status(self.scheduler.status)  # ready: the first status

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
        scheduler = self.scheduler
        self._wrench_sub = TakeOnlySubscription(self, WrenchStamped, T.WRENCH.name, inputs)
        if self.mode == "timer":  # the timer takes the newest state itself: no callback per message
            self._state_sub = TakeOnlySubscription(self, JointState, T.JOINT_STATES.name, inputs)
        else:
            self._state_sub = self.create_subscription(
                JointState, T.JOINT_STATES.name, self._guarded(scheduler.on_state), inputs,
                raw=True)
        self.create_subscription(MultiDOFJointTrajectory, T.REFERENCE.name,
                                 self._guarded(self._on_reference), latched)
        # ~/target_pose, ~/target_twist, ~/wrench_reference (docs/nodes.md, "Driving the arm")
        for msg_type, topic, callback in TargetInputs(self.runtime).topics:
            self.create_subscription(msg_type, topic, self._guarded(callback), TARGET_QOS)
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
        # the controller's state (ready, reference, input; docs/nodes.md), latched
        self._status_pub = pub(DiagnosticStatus, T.CONTROLLER_STATUS.private, latched)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(scheduler.watchdog_period, self._guarded(scheduler.on_watchdog),
                          clock=steady)
        retry = (self.create_timer(WRENCH_POLL, self._guarded(scheduler.on_wrench_retry),
                                   clock=steady, autostart=False)
                 if self.mode == "lockstep" else None)
        self.port.connect(
            self._state_sub, self._wrench_sub, retry, self._status_pub,
            dict(command=self._cmd_pub, stamped=self._cmd_stamped_pub, error=self._error_pub,
                 orientation_error=self._orientation_error_pub, null=self._null_pub,
                 null_reference=self._null_ref_pub, manipulability=self._manip_pub,
                 force=self._force_pub),
            self.joints, self.base_frame, self.arm.task_axes, self.arm.r)
        if self.mode == "timer":
            self.create_timer(self.period_ns * 1e-9, self._guarded(scheduler.on_timer))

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

    # ------------------------------------------------------------------ inputs

    def _on_reference(self, msg):
        try:
            start, reference = reference_from_message(msg, self.arm, self.base_frame)
            if reference.m != self.arm.m:
                raise ReferenceError(f"reference has {reference.m} coordinates, the task {self.arm.m}")
        except ReferenceError as exc:
            kind = "reference-" + " ".join(str(exc).split()[:2])  # one throttle per kind of fault
            self.runtime.log(kind, "error",
                             f"rejected /idic/reference: {exc}; keeping the previous reference")
            return
        self.scheduler.on_reference(reference, start)

    def _on_zero_ft_sensor(self, request, response):
        """~/zero_ft_sensor: the mean of the recent valid wrenches becomes ft_bias."""
        bias, frame, count = self.runtime.wrench.bias_from_recent()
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
            node.scheduler.stop()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except P.StartupError as exc:
        print(f"[{NODE_NAME}] error: {exc}", file=sys.stderr, flush=True)
        return 2
    finally:
        if node is not None:
            if hasattr(node, "runtime"):
                print(f"[{NODE_NAME}] {node.runtime.stats.summary()}", file=sys.stderr, flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
