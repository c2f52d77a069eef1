"""The controller's runtime pieces assembled, and what every mode does alike (docs/nodes.md).

:class:`ControllerRuntime` builds the pieces of ``runtime/`` from the parameter values (core
controller, reference joiner, command shaper, safe command, control loop, state and wrench
intake, watchdog, latency, statistics) and owns what does not depend on when a tick happens:
the last valid state, the force of a wrench reading, staged parameter changes applied at the
next tick, a restart of the tick sequence, the safe command, the latency bookkeeping and what a
tick reports (joins, failures, slow ticks).  When a tick happens is
:mod:`~ddarm_idic.runtime.scheduler`'s.  ROS-free: arrays, integer ns and a logger.
"""

from __future__ import annotations

import time

import numpy as np

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_pose, force_in_task_axes
from ddarm_idic.core.laws import LAW_DESCRIPTIONS, ImpedanceGains, TaskReference
from ddarm_idic.core.payload import Payload, PayloadCarrier

from . import gc_pauses
from . import watchdog as W
from .command_shaper import CommandShaper
from .control_loop import ControlLoop
from .driver_rate import DriverRateCheck
from .envelope import ENVELOPE_NAMES, Envelope, capped_stream_limits, limits_from
from .gain_staging import GainRamp, GainStaging, PayloadRamp, gain_matrix, gains_with
from .latency import LatencyEstimator, StatePredictor
from .log_throttle import Throttle
from .force_reference import ForceReference
from .law_choice import law_in_effect, reachable_laws
from .reference_joiner import ReferenceJoiner, describe
from .reference_source import describe_stream_event, describe_switch
from .safe_command import SafeCommand
from .safety_latch import SafetyLatch
from .state_intake import JointStateIntake, StatePeriod
from .statistics import TickStatistics
from .target_stream import StreamLimits, TargetStream
from .task_targets import joiner_dimension
from .wrench_intake import WrenchIntake

#: Minimum interval (wall) between two log lines of the same kind.
LOG_INTERVAL = 1.0
#: A tick (state callback to command published) slower than this (s) is logged.
SLOW_TICK = 0.05
#: Parameters that change the impedance gains.
GAIN_NAMES = frozenset({"alpha", "Bd", "Kd", "beta_N", "kappa"})
#: The streamed target's limit parameters and the StreamLimits field of each.
STREAM_LIMITS = {"target_max_velocity": "velocity", "target_max_acceleration": "acceleration",
                 "target_max_jerk": "jerk"}
#: Parameters of the payload (ramped to like the gains, over gain_ramp_time).
PAYLOAD_NAMES = frozenset({"payload_mass", "payload_com", "payload_inertia"})


def stream_limits(values: dict, base: StreamLimits = StreamLimits()) -> StreamLimits:
    """``base`` with the target_max_* values among ``values`` (pairs: translation, rotation)."""
    return StreamLimits(**{field: tuple(float(v) for v in values.get(name, getattr(base, field)))
                           for name, field in STREAM_LIMITS.items()})


def _payload(values) -> Payload:
    return Payload(float(values["payload_mass"]), tuple(float(c) for c in values["payload_com"]),
                   tuple(float(i) for i in values["payload_inertia"]))


class LawUnavailable(ValueError):
    """The control law cannot run this task or objective (a start-up error)."""


class ControllerRuntime:
    """The pieces and the mode-independent rules (see the module docstring).

    ``values``: the declared parameter values by name (contract/controller.py), ``order``: the
    model index of each of ``joints``, ``law``: the law in effect.
    """

    def __init__(self, arm, joints, order, values, law, controller_law, period_ns, logger,
                 staging=None, clock=time.monotonic, perf=time.perf_counter, source_names=None):
        v, m = values, arm.m
        self.arm, self.joints, self.period_ns = arm, list(joints), int(period_ns)
        self.controller_law = controller_law
        self.logger = logger
        self.log = Throttle(logger, LOG_INTERVAL)
        self.staging = staging if staging is not None else GainStaging()
        self._clock, self._perf = clock, perf
        self.gc = gc_pauses.PROCESS.install()
        self._gc_mark = self.gc.total  # the collector's time up to the last report
        self._inverse = np.argsort(order)
        try:
            self.controller = IdicController(
                arm,
                ImpedanceGains(alpha=v["alpha"], Bd=gain_matrix(v["Bd"], m)[0],
                               Kd=gain_matrix(v["Kd"], m)[0], beta_N=v["beta_N"],
                               kappa=v["kappa"]),
                torque_limits=self.model_order(v["torque_limits"]), law=law,
                basis=v["null_basis"], objective=v["objective"],
                singular_threshold=v["singular_threshold"], null_ramp_time=v["null_ramp_time"],
                null_speed_limit=v["null_speed_limit"], control_period=self.period_ns * 1e-9,
            )
        except ValueError as exc:
            raise LawUnavailable(f"controller_law: {exc}") from None
        self.joiner = ReferenceJoiner(
            joiner_dimension(arm), v["join_max_speed"], v["join_max_acceleration"],
            v["join_position_tolerance"], v["join_velocity_tolerance"])
        self.shaper = CommandShaper(order, self.period_ns * 1e-9, v["torque_rate_limit"])
        self.safe = SafeCommand(arm, v["safe_command"], self.model_order(v["hold_damping"]),
                                self.model_order(v["torque_limits"]))
        self.ramp = GainRamp(self.controller.gains, round(v["gain_ramp_time"] * 1e9))
        self.envelope = Envelope(arm, limits_from(v), v["join_max_acceleration"],
                                 source_names)
        self.stream_limits = stream_limits(v)  # as set; the stream's: capped (envelope)
        self.stream = TargetStream(arm.task_axes, capped_stream_limits(
            self.stream_limits, self.envelope.max_speed), v["twist_timeout"])
        self.force_reference = ForceReference(arm, v["base_frame"])
        self.loop = ControlLoop(arm, self.controller, self.joiner, self.shaper, self.safe,
                                StatePredictor(arm), self.ramp, v["impedance_frame"],
                                self.stream, self.force_reference, v["base_frame"],
                                self.envelope)
        self.source = self.loop.source
        self.intake = JointStateIntake(joints, order, arm.n)
        self.payload = PayloadRamp(PayloadCarrier(arm), _payload(v), self.ramp.ramp_time_ns)
        self.loop.payload = self.payload
        self.wrench = WrenchIntake(arm, v["ft_sign"], v["ft_bias"], tool=self.payload,
                                   tool_compensation=v["ft_tool_compensation"])
        self._in_band = False  # the last tick was in the singular band
        # the envelope's latched stops (contact force, measured speed, ~/stop): docs/safety.md
        self.latch = SafetyLatch(arm, v["max_contact_force"], v["contact_force_periods"],
                                 v["max_measured_speed"])
        self.watchdog = W.StaleWatchdog(v["stale_periods"], v["stale_timeout_min"])
        self.latency = LatencyEstimator()
        self.state_period = StatePeriod()
        self.driver_rate = DriverRateCheck(v["max_driver_period"])
        self.stats = TickStatistics()
        self.use_force_feedback = v["use_force_feedback"]
        self.latency_compensation = v["latency_compensation"]
        self.command_delay_ns = int(round(v["command_delay"] * 1e9))
        self.zero_m = np.zeros(m)
        self.q = self.dq = None  # last valid state (model order)
        self.input_valid = False  # the last state validated was valid
        self.last_state_wall = None  # wall time of the newest state (warnings only)
        self.update_wrench_age()

    def model_order(self, values) -> np.ndarray:
        """Per-joint values in ``joints`` order, in model order."""
        return np.asarray(values, dtype=float)[self._inverse]

    # ------------------------------------------------------------------ inputs

    def accept_state(self, arrays):
        """(q, dq) in model order from (names, positions, velocities), or None: rejected and
        logged (``arrays`` None: not deserializable, already logged; the last state stays)."""
        if arrays is None:
            return None
        state, why = self.intake.accept(*arrays)
        self.input_valid = why is None
        if why is not None:
            self.log(f"state-{why.kind}", "warn",
                     f"rejected JointState: {why.why}; keeping the last valid state")
            return None
        self.q, self.dq = state
        self.last_state_wall = self._clock()
        return state

    def force(self, reading, q, tick_ns):
        """f (base frame, task axes) of a wrench reading (frame_id, force, torque, stamp ns) at
        configuration q; None (not deserializable, already logged): f = 0."""
        if reading is None:
            return self.zero_m
        frame, force, torque, stamp = reading
        f, why = self.wrench.force(frame, force, torque, stamp, q, tick_ns)
        if why is not None:
            self.log(f"wrench-{why.kind}", "warn", why.why)
        return f

    # ------------------------------------------------------------------ ticks

    def report(self, result, stamp, arrival, latency):
        """What a tick (a :class:`~ddarm_idic.runtime.control_loop.TickResult`) tells the log
        and the statistics; ``arrival``: its state callback (``perf`` clock, s)."""
        if result.switch is not None:
            self.logger.info(describe_switch(result.switch))
        if result.event is not None:
            self.stats.joins += result.event.plan is not None
            self.logger.info(describe(result.event))
        if result.stream_event is not None:
            self.logger.info(describe_stream_event(result.stream_event, self.stream.twist_timeout))
        for kind, text in result.notes:  # the envelope clamped (at most one a second per kind)
            self.log(kind, "warn", text)
        if self.source.tick_rejection is not None:
            self.log("stream-refused", "error", self.source.tick_rejection)
            self.source.tick_rejection = None
        if result.failure is not None:
            self.stats.safe_commands += 1
            self.log(result.failure.split()[0], "error",
                     f"{result.failure}: commanding the safe command ({self.safe.kind})")
        if result.out is not None and result.out.sigma_min is not None:
            self._report_band(result.out)
        took = self._perf() - arrival
        self.stats.tick(took, latency)
        gc_s, self._gc_mark = self.gc.total - self._gc_mark, self.gc.total
        if took > SLOW_TICK:
            self.log("slow", "warn", f"tick at {stamp * 1e-9:.6f} s took {took * 1e3:.1f} ms "
                     f"(garbage collection since the tick before: {gc_s * 1e3:.1f} ms)")

    def check_pauses(self):
        """A garbage collection longer than SLOW_TICK since the last call (the watchdog's): a
        warning, inside a tick or not (a pause between ticks delays the next one just as well)."""
        took, generation = self.gc.take_recent()
        if took > SLOW_TICK:
            self.log("gc-pause", "warn", f"a garbage collection (generation {generation}) "
                     f"paused the controller {took * 1e3:.1f} ms")

    def _report_band(self, out):
        """A throttled warning while sigma_min(J) is below singular_threshold, a line when it
        is out again."""
        inside = out.damping > 0.0
        text = f"sigma_min(J) = {out.sigma_min:.4g}, m(q) = {out.manipulability:.4g}"
        if inside:
            self.log("singular-band", "warn", (
                f"near a singularity: {text} < singular_threshold "
                f"{self.controller.singular_threshold:g}: damped inverse, null reference faded"))
        elif self._in_band:
            self.logger.info(f"out of the singular band again: {text}")
        self._in_band = inside

    def record_latency(self, latency):
        est = self.latency
        before = est.clock_mismatch
        est.record(latency)
        if est.clock_mismatch != before:
            if est.clock_mismatch:
                self.logger.warn(
                    f"state stamps are {latency * 1e-6:.1f} ms from this node's clock: not a "
                    "latency (clocks not synchronised? a driver lagging its own clock?); latency "
                    "compensation uses command_delay only")
            else:
                self.logger.info("state stamps on this node's clock again: latency measured")

    def restart(self, why):
        """A new tick sequence (a restarted driver): forget what belonged to the old one."""
        self.logger.info(f"{why}: restarting the tick sequence")
        self.source.resume(after_stale=False)
        self.envelope.reset()
        self.controller.reset()
        self.ramp.finish(restart=True)
        self.payload.finish()
        self.latency.reset()
        self.state_period.reset()
        self.shaper.last[:] = 0.0

    def activate(self):
        """A new activation (docs/nodes.md "Lifecycle"): the next valid state is the first, its
        pose the hold target (or the start of the join to a reference received meanwhile), as
        at the node's start; the command rate limit ramps from the last command sent."""
        self.source.resume(after_stale=False)
        self.envelope.reset()
        self.controller.reset()
        self.ramp.finish(restart=True)
        self.latency.reset()
        self.state_period.forget()  # the driver is measured afresh (runtime/driver_rate.py)
        self.driver_rate.reset()
        self.watchdog = W.StaleWatchdog(self.watchdog.stale_periods, self.watchdog.floor_s)
        self.q = self.dq = None
        self.input_valid = False
        self.last_state_wall = None

    def rejoin(self):
        """After ~/resume (docs/safety.md): control from where the arm is, as after a stale
        period: the hold re-captured there (a moving arm brought to rest within the join
        limits), or an input received while stopped joined from the arm's pose and velocity."""
        self.logger.info("resumed: controlling from where the arm is")
        self.source.resume(after_stale=True)
        self.envelope.reset()  # as at an activation: nothing governed from before the stop
        self.controller.reset()

    def safe_command(self, elapsed_s: float, q=None, dq=None) -> list:
        """The safe command at the last valid state (or at ``q``, ``dq``), ``elapsed_s`` after
        it (counted)."""
        q, dq = (self.q, self.dq) if q is None else (q, dq)
        command = self.shaper.safe(self.safe.torque(q, dq, elapsed_s))
        self.stats.safe_commands += 1
        return command

    # ------------------------------------------------------------------ parameters

    def apply_staged(self):
        """Swap in the parameter changes accepted since the last tick, all together."""
        staged = self.staging.take()
        if not staged:
            return
        ramp, note = self.ramp, ""
        if "gain_ramp_time" in staged:  # first: it times a gain or payload change set with it
            ramp.ramp_time_ns = self.payload.ramp_time_ns = round(staged["gain_ramp_time"] * 1e9)
        if staged.keys() & GAIN_NAMES:
            if ramp.ramp_time_ns > 0:
                note = (f" (gains ramped over {ramp.ramp_time_ns * 1e-9:g} s"
                        + (", from the gains of the ramp in progress)" if ramp.ramping else ")"))
            ramp.set_target(gains_with(ramp.target, staged, self.arm.m))
        if staged.keys() & ENVELOPE_NAMES:  # validated; a governed state goes on from where it is
            self.envelope.set_limits(limits_from(staged, self.envelope.limits))
        if staged.keys() & (STREAM_LIMITS.keys() | {"max_cartesian_speed"}):  # from the next plan
            self.stream_limits = stream_limits(staged, self.stream_limits)
            self.stream.set_limits(capped_stream_limits(self.stream_limits,
                                                        self.envelope.max_speed))
        setters = {
            "weighting": self._set_weighting,
            "torque_limits": self._set_torque_limits,
            "use_force_feedback": lambda v: setattr(self, "use_force_feedback", v),
            "torque_rate_limit": lambda v: setattr(self.shaper, "rate_limit", v),
            "latency_compensation": lambda v: setattr(self, "latency_compensation", v),
            "command_delay": lambda v: setattr(self, "command_delay_ns", int(round(v * 1e9))),
            "stale_periods": lambda v: setattr(self.watchdog, "stale_periods", v),
            "max_driver_period": self.driver_rate.set_limit,
            "stale_timeout_min": lambda v: setattr(self.watchdog, "floor_s", v),
            "safe_command": self.safe.set_kind,
            "hold_damping": lambda v: setattr(self.safe, "damping", self.model_order(v)),
            "join_max_speed": lambda v: setattr(self.joiner, "max_speed", v),
            "join_max_acceleration": self._set_join_acceleration,
            "join_position_tolerance": lambda v: setattr(self.joiner, "position_tolerance", v),
            "join_velocity_tolerance": lambda v: setattr(self.joiner, "velocity_tolerance", v),
            "ft_sign": self.wrench.set_sign,
            "ft_bias": self.wrench.set_bias,
            "ft_tool_compensation": lambda v: setattr(self.wrench, "tool_compensation", v),
            "singular_threshold": lambda v: setattr(self.controller, "singular_threshold", v),
            "null_speed_limit": lambda v: setattr(self.controller, "null_speed_limit", v),
            "null_ramp_time": lambda v: setattr(self.controller, "null_ramp_time", v),
            "twist_timeout": self.stream.set_twist_timeout,
            **self.latch.setters,
        }
        if staged.keys() & PAYLOAD_NAMES:  # the three together: the new target, ramped to
            target = self.payload.target
            self.payload.change(_payload({
                "payload_mass": target.mass, "payload_com": target.com,
                "payload_inertia": target.inertia, **staged}))
            if self.payload.ramping:
                note += f" (payload ramped over {self.payload.ramp_time_ns * 1e-9:g} s)"
        for name, value in staged.items():
            if name in setters:
                setters[name](value)
        self.update_wrench_age()
        self.logger.info(f"applied {sorted(staged)}{note}")

    def warn_weighting_deprecated(self, weighting):
        law = law_in_effect(self.controller_law, weighting)[0]
        self.logger.warn(
            f"weighting '{weighting}' is deprecated: use controller_law (read-only) to choose the "
            f"law; running {law} (controller_law {self.controller_law})")

    def _set_weighting(self, value):
        """The deprecated runtime switch (validated against controller_law by the cross check)."""
        law = law_in_effect(self.controller_law, value)[0]
        if value:
            self.warn_weighting_deprecated(value)
        if law != self.controller.law:
            self.controller.law = law
            self.logger.info(f"law now {law} ({LAW_DESCRIPTIONS[law]})")

    def _set_join_acceleration(self, value):
        self.joiner.max_acceleration = value
        self.envelope.acceleration = float(value)

    def _set_torque_limits(self, value):
        limits = self.model_order(value)
        self.controller.torque_limits = limits
        self.safe.torque_limits = limits

    def update_wrench_age(self):
        """The oldest wrench (stamp age) a tick uses: the stale timeout of the tick period."""
        self.wrench.max_age_ns = int(W.stale_timeout_s(
            self.period_ns, self.watchdog.stale_periods, self.watchdog.floor_s) * 1e9)

    # ------------------------------------------------------------------ start-up

    def warm_up(self):
        """Run the tick once per path before the first state, so the first real tick is not
        slow: the law's (compiled kernels loaded or compiled, first-call costs paid) and those
        of the laws the deprecated ``weighting`` may switch to at runtime."""
        arm, controller, zero = self.arm, self.controller, self.zero_m
        rng = np.random.default_rng(0)
        q = 0.5 + rng.uniform(-1.0, 1.0, arm.n)  # bent, away from the stretched-out singularity
        p, R = end_effector_pose(arm, q)
        reference = TaskReference(p[arm.position_axes], zero, zero,
                                  R if arm.has_orientation else None)
        law = controller.law
        try:
            for other in reachable_laws(self.controller_law):
                controller.law = other
                for secondary in (True, False):
                    controller.compute(q, rng.normal(size=arm.n), zero, reference, secondary)
            force_in_task_axes(arm, q, arm.ee_frame_id, (1.0, 0.0, 0.0))
            self.loop.predictor.predict(q, q, q, zero + 1.0, 1e-3)
            self.safe.torque(q, q, 0.0)
        except Exception as exc:  # a warm-up problem must not stop the node; ticks report theirs
            self.logger.warn(f"warm-up tick failed: {exc}")
        finally:
            controller.law = law
            controller.reset()
