"""idic_controller: the inertially decoupled impedance controller (IDIC) as a ROS 2 managed node.

A shell: it declares the parameters, converts messages (``ros/conversions.py``) and hands the
rest to the ROS-free runtime: :class:`~ddarm_idic.runtime.controller_runtime.ControllerRuntime`
(the pieces, what a tick does) and the mode's scheduler (``runtime/scheduler.py``: which state
becomes a tick when), which publishes through ``ros/controller_port.py``.  Its lifecycle
(``rclpy.lifecycle``): configure loads the model, declares and checks the parameters and warms
up the tick; activate starts commanding, holding the arm where it is; deactivate sends the safe
command for ``stop_ramp_time``, then nothing; ``autostart`` (default) does configure and
activate at start.  Topics, parameters, modes, lifecycle and rules: ``docs/nodes.md``; the
lockstep protocol: ``docs/interfaces.md``; a real arm: ``docs/real_arm.md``.
"""

from __future__ import annotations

import gc
import sys

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.laws import LAW_DESCRIPTIONS
from ddarm_idic.core.reference import ReferenceError
from ddarm_idic.ros.controller_port import ControllerPort
from ddarm_idic.ros.managed_node import ManagedNode
from ddarm_idic.ros.conversions import diagnostic_status, reference_from_message
from ddarm_idic.ros.model_source import (
    load_model_one_line,
    model_from_urdf,
    wait_for_robot_description,
)
from ddarm_idic.ros import controller_process, parameters as P
from ddarm_idic.ros.qos import COMMAND_WRITER_QOS, RECORD_QOS
from ddarm_idic.ros.rclpy_internal import TakeOnlySubscription
from ddarm_idic.ros.safety_services import attach_safety
from ddarm_idic.runtime.memory_lock import describe_locked, lock_memory
from ddarm_idic.runtime.safety_latch import describe_error
from ddarm_idic.ros.target_inputs import TARGET_QOS, TargetInputs
from ddarm_idic.runtime.controller_runtime import ControllerRuntime, LawUnavailable
from ddarm_idic.runtime.gain_staging import GainStaging
from ddarm_idic.contract import topics as T
from ddarm_idic.contract.controller import (AUTOSTART, MODEL_SOURCE, MODEL_SOURCES, SOURCE_TOPICS,
                                            controller_cross_check, controller_parameters)
from ddarm_idic.runtime.law_choice import law_in_effect
from ddarm_idic.runtime.scheduler import WRENCH_POLL, make_scheduler
from ddarm_idic.runtime.status import LifecycleStatus

NODE_NAME = "idic_controller"
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class IdicControllerNode(ManagedNode):
    """The idic_controller managed node (docs/nodes.md "Lifecycle").

    Created unconfigured with ``use_sim_time``, ``autostart`` and ``~/status``; each
    transition's work is in ``_configure``, ``_activate``, ... (run by
    :class:`~ddarm_idic.ros.managed_node.ManagedNode`: a StartupError fails the transition, any
    other exception goes to error processing; both are logged with the reason).
    """

    def __init__(self, stop_requested=lambda: False, freeze_gc=False, **kwargs):
        super().__init__(NODE_NAME, **kwargs)  # ManagedNode: transitions, owned entities
        self._freeze_gc = freeze_gc  # the process's node (main): gc.freeze() after a configure
        self._lock_memory = self._memory_locked = False  # lock_memory (settle_process)
        P.declare_use_sim_time(self, True)  # the simulator's clock unless told otherwise
        self.autostart = self._declare(AUTOSTART)
        self._model_declaration_error = None  # the model parameters could not all be declared
        self._stop_requested = stop_requested
        self.stats = None  # the tick statistics of the last configuration (the exit line)
        self._validation = self.scheduler = self.runtime = None
        self._status_pub = self.create_publisher(
            DiagnosticStatus, T.CONTROLLER_STATUS.private, LATCHED)
        self._lifecycle = LifecycleStatus()  # until configured (then the scheduler's view)

    # ------------------------------------------------------------------ lifecycle

    @property
    def lifecycle_status(self):
        """What ~/status shows (a LifecycleStatus: the scheduler's once configured)."""
        return self.scheduler.view if self.scheduler is not None else self._lifecycle

    def _publish_lifecycle(self, state, error=""):
        view = self.lifecycle_status
        view.set_state(state, error)
        self._status_pub.publish(diagnostic_status(view, self.get_name()))

    def _activate(self):
        self.scheduler.activate()
        if not self.quiet:
            self.get_logger().info(
                "active: commanding, holding the end-effector where the arm is at the next valid "
                "JointState" + (" (or joining the input received meanwhile)"
                                if self.runtime.joiner.reference is not None
                                or self.runtime.source.pending is not None else ""))

    def _deactivate(self):
        self.scheduler.deactivate(float(self.get_parameter("stop_ramp_time").value))

    def _cleanup(self):
        self._release()
        self._publish_lifecycle("unconfigured")
        self.get_logger().info("cleaned up: everything released, unconfigured")

    def _shutdown(self):
        if self.scheduler is not None:
            self.scheduler.stop()  # active, real-time modes: the last command is the safe one
        self._release()
        self._publish_lifecycle("finalized")
        self.finalized = True
        self.get_logger().info("shut down: finalized")

    def _release(self):
        """Destroy what configure created (readers, publishers, timers, the service) and drop
        the runtime; the parameters stay declared (rclpy cannot undeclare read-only ones)."""
        self.release_owned()
        if self._validation is not None:
            self._validation.detach()
            self._validation = None
        if self.scheduler is not None:
            self._lifecycle = LifecycleStatus()
        for name in ("scheduler", "runtime", "port", "arm", "_staging", "_state_sub",
                     "_wrench_sub"):
            setattr(self, name, None)

    # ------------------------------------------------------------------ configure

    def _declare(self, spec):
        """Declare one parameter of :func:`controller_parameters` with its descriptor (once:
        a later configure reads the value it has)."""
        if self.has_parameter(spec.name):
            return self.get_parameter(spec.name).value
        return P.declare_spec(self, spec)

    def _configure(self):
        # A parameter whose override cannot be declared stays undeclared, so a later configure
        # meets the same override and fails with the same reason (overrides are read when the
        # node starts: fix the file, restart the node).  The model parameters are declared as
        # a block: after a failure inside it, its reason stands for the whole block.
        if self._model_declaration_error is not None:
            raise P.StartupError(self._model_declaration_error)
        if not self.has_parameter("joints"):  # the last of the model parameters
            try:
                P.declare_model_parameters(self)
            except P.StartupError as exc:
                self._model_declaration_error = str(exc)
                raise
        model_source = self._declare(MODEL_SOURCE)
        if model_source not in MODEL_SOURCES:
            raise P.StartupError(
                f"invalid parameter model_source: must be one of {list(MODEL_SOURCES)}")
        if model_source == "robot_description":
            P.model_choice(self, urdf_from_topic=True)  # a contradiction is reported before waiting
            # outside the capture: its log lines show
            urdf = wait_for_robot_description(self, LATCHED, self._stop_requested)
            loader = lambda: model_from_urdf(self, urdf)  # noqa: E731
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
            cross_check=controller_cross_check,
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
                self.get_logger(), self._staging, source_names=SOURCE_TOPICS)
        except LawUnavailable as exc:  # a law that cannot run this task or objective
            raise P.StartupError(str(exc)) from None
        self.stats = rt.stats
        self.port = ControllerPort(self, rt.log)
        sim_time = bool(self.get_parameter("use_sim_time").value)
        self.scheduler = make_scheduler(self.mode, rt, self.port, sim_time,
                                        v["wait_for_reference"], active=False)

        if v["weighting"]:
            rt.warn_weighting_deprecated(v["weighting"])
        rt.warm_up()
        self._make_interfaces(v["input_reliability"])
        self.get_logger().info(
            f"IDIC controller ready: mode {self.mode}, {v['control_rate']:g} Hz, law {law} "
            f"({LAW_DESCRIPTIONS[law]}), joints {joints}, task rows {arm.task_axes.tolist()} "
            f"(m={m}, n={n}, r={arm.r}), objective {v['objective']}, {v['null_basis']} null basis, "
            "safe command "
            f"{v['safe_command']}; "
            + ("no tick before /idic/reference arrives (wait_for_reference)"
               if self.scheduler.reference_wait
               else "holding the end-effector until a reference arrives")
        )
        self._lock_memory = v["lock_memory"] and self.mode != "lockstep"
        if not self.quiet:
            self._publish_lifecycle("inactive")
            if self._freeze_gc:
                self.settle_process()  # as main() does after an autostart

    def settle_process(self):
        """After a configure, for the ticks to come: everything allocated so far out of the
        garbage collector's view (gc.freeze: its full passes over them were pauses of tens of
        ms between ticks) and, with ``lock_memory`` in the real-time modes, the process's pages
        locked into RAM (runtime/memory_lock.py), said once in the log."""
        gc.freeze()
        if self.runtime is not None:
            self.runtime.gc.take_recent()  # the pauses of the set-up are not the run's
        if self._lock_memory and not self._memory_locked:
            why = lock_memory()
            if why is None:
                self._memory_locked = True
                self.get_logger().info(f"memory locked (mlockall): {describe_locked()}")
            else:
                self.get_logger().warn(f"lock_memory: {why}; running unlocked")
                self._lock_memory = False  # said once

    def _make_interfaces(self, reliability):
        if reliability == "auto":
            # lockstep: a tick state must not be lost; real time: the newest state, never a
            # reliable writer's backlog of old ones re-sent to a reader that lagged
            reliability = "reliable" if self.mode == "lockstep" else "best_effort"
        inputs = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1,
            reliability=(ReliabilityPolicy.RELIABLE if reliability == "reliable"
                         else ReliabilityPolicy.BEST_EFFORT),
        )
        scheduler, own = self.scheduler, self.own
        take_only = TakeOnlySubscription.destroy
        self._wrench_sub = own(take_only, TakeOnlySubscription(
            self, WrenchStamped, T.WRENCH.name, inputs))
        if self.mode == "timer":  # the timer takes the newest state itself: no callback per message
            self._state_sub = own(take_only, TakeOnlySubscription(
                self, JointState, T.JOINT_STATES.name, inputs))
        else:
            self._state_sub = own(self.destroy_subscription, self.create_subscription(
                JointState, T.JOINT_STATES.name, self._guarded(scheduler.on_state), inputs,
                raw=True))
        own(self.destroy_subscription, self.create_subscription(
            MultiDOFJointTrajectory, T.REFERENCE.name, self._guarded(self._on_reference), LATCHED))
        # ~/target_pose, ~/target_twist, ~/wrench_reference (docs/nodes.md, "Driving the arm")
        for msg_type, topic, callback in TargetInputs(self.runtime).topics:
            own(self.destroy_subscription, self.create_subscription(
                msg_type, topic, self._guarded(callback), TARGET_QOS))
        own(self.destroy_service,
            self.create_service(Trigger, "~/zero_ft_sensor",
                                self._guarded(self._on_zero_ft_sensor, service=True)))
        # ~/stop, ~/resume, limits_read_only (safety.md)
        attach_safety(self, own, scheduler, self._guarded)

        def pub(msg_type, topic, qos):
            return own(self.destroy_publisher, self.create_publisher(msg_type, topic, qos))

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
        # the controller's state (lifecycle, ready, reference, input; docs/nodes.md): latched,
        # created with the node (it reports the lifecycle state before configure too)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        own(self.destroy_timer, self.create_timer(
            scheduler.watchdog_period, self._guarded(scheduler.on_watchdog), clock=steady))
        retry = (own(self.destroy_timer, self.create_timer(
            WRENCH_POLL, self._guarded(scheduler.on_wrench_retry), clock=steady, autostart=False))
                 if self.mode == "lockstep" else None)
        self.port.connect(
            self._state_sub, self._wrench_sub, retry, self._status_pub,
            dict(command=self._cmd_pub, stamped=self._cmd_stamped_pub, error=self._error_pub,
                 orientation_error=self._orientation_error_pub, null=self._null_pub,
                 null_reference=self._null_ref_pub, manipulability=self._manip_pub,
                 force=self._force_pub),
            self.joints, self.base_frame, self.arm.task_axes, self.arm.r)
        if self.mode == "timer":
            own(self.destroy_timer, self.create_timer(
                self.period_ns * 1e-9, self._guarded(scheduler.on_timer)))

    def _guarded(self, callback, service=False, name=None):
        """``callback``, quiet when the context is shut down while it runs (an external
        shutdown): the rcl context turns invalid before rclpy's ``ok()`` says so.  A call of a
        configuration that cleanup, shutdown or error processing released (the executor had it
        queued: its readers are gone) is dropped.  Any other exception is a latched stop
        (``callback_error``, docs/safety.md): the node goes on, the safe command from the next
        tick; only if that fails too does the exception end the node.  A ``service``'s callback
        (request, response) always answers: success false and the reason when it was dropped
        or raised."""
        configuration = self.scheduler
        name = name or getattr(callback, "__name__", "a").lstrip("_")

        def refused(args, message):
            if not service:
                return None
            response = args[1]
            response.success, response.message = False, message
            return response

        def run(*args):
            if not self.context.ok() or self.scheduler is not configuration:
                return refused(args, "not configured")
            try:
                return callback(*args)
            except KeyboardInterrupt:
                return refused(args, "shutting down")  # the spin loop ends by itself
            except Exception as exc:
                text = str(exc)
                if (not self.context.ok() or "context is invalid" in text
                        or "destruction was requested" in text):
                    return refused(args, "shutting down")
                try:
                    configuration.callback_failed(name, exc)
                except Exception:
                    raise exc from None
                return refused(args, f"failed: {describe_error(exc)}; stopped by callback_error, "
                                     "the safe command until ~/resume")
        return run

    # ------------------------------------------------------------------ inputs

    def _on_reference(self, msg):
        try:
            start, reference = reference_from_message(msg, self.arm, self.base_frame)
            if reference.m != self.arm.m:
                raise ReferenceError(
                    f"reference has {reference.m} coordinates, the task {self.arm.m}")
        except ReferenceError as exc:
            kind = "reference-" + " ".join(str(exc).split()[:2])  # one throttle per kind of fault
            self.runtime.log(kind, "error",
                             f"rejected /idic/reference: {exc}; keeping the previous reference")
            return
        self.scheduler.on_reference(reference, start)

    def _on_zero_ft_sensor(self, request, response):
        """~/zero_ft_sensor: the mean of the recent valid wrenches becomes ft_bias."""
        if self.runtime is None:  # a request the executor had queued before a cleanup
            response.success, response.message = False, "not configured"
            return response
        bias, frame, count = self.runtime.wrench.bias_from_recent()
        if bias is None:
            response.success, response.message = False, f"not zeroed: {frame}"
            return response
        result = self.set_parameters(
            [rclpy.parameter.Parameter("ft_bias", value=[float(b) for b in bias])])[0]
        response.success = result.successful
        response.message = (
            f"ft_bias = {np.round(bias, 6).tolist()} (fx fy fz tx ty tz in '{frame}', mean of the "
            f"last {count} wrenches); applied at the next tick" if result.successful
            else result.reason)
        self.get_logger().info(f"~/zero_ft_sensor: {response.message}")
        return response

    def destroy_node(self):
        self._release()
        return super().destroy_node()


def main(args=None):
    """The process: signals, autostart, the spin loop, the exit line (ros/controller_process.py)."""
    return controller_process.run(
        lambda stop_requested: IdicControllerNode(stop_requested, freeze_gc=True), NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
