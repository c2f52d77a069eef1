"""Tick scheduling: which input becomes a control tick when, per mode (docs/nodes.md "Ticks").

One class per ``mode``, all on a :class:`~ddarm_idic.runtime.controller_runtime.ControllerRuntime`
and a port (the node's messages and publishers, :class:`Port`):

* :class:`LockstepScheduler`: a tick per tick state
  (:class:`~ddarm_idic.runtime.tick_rules.LockstepTickRule`); the tick waits for the wrench with
  its stamp while a wrench publisher exists; with ``wait_for_reference`` the newest state is held
  until the reference arrives; a re-publication is answered with the cached command when the rule
  says so.  Sim time only: wall time is used for warnings, never for a decision.
* :class:`RealtimeScheduler`: a tick on the first state at or after each period boundary
  (:class:`~ddarm_idic.runtime.tick_rules.PeriodCrossingTickRule`), the state predicted over the
  latency horizon; ignored states keep the driver alive; stale input gets the safe command; no
  command while the driver's state period is being measured or too long for the gains
  (:class:`~ddarm_idic.runtime.driver_rate.DriverRateCheck`).
* :class:`TimerScheduler`: a tick per timer call from the newest valid state, on the node clock;
  the driver-rate check as in realtime mode, the driver's period from its writer's publication
  sequence numbers (the reader keeps only the newest state).

The watchdog call (:meth:`Scheduler.on_watchdog`) reports wrench publishers and long waits and,
in the real-time modes, acts on stale input (:class:`~ddarm_idic.runtime.watchdog.StaleWatchdog`).
Status changes go to the port (:class:`~ddarm_idic.runtime.status.ControllerStatus` behind the
lifecycle state, :class:`~ddarm_idic.runtime.status.LifecycleStatus`).

Lifecycle (docs/nodes.md "Lifecycle"): a scheduler made ``active=False`` commands nothing until
:meth:`Scheduler.activate` (the next valid state's pose is the hold target);
:meth:`Scheduler.deactivate` forgets the reference and sends the safe command for
``stop_ramp_time`` (:class:`~ddarm_idic.runtime.stop_ramp.StopRamp`: on the tick stamps in
lockstep, on the watchdog's clock otherwise), then nothing.  A lockstep controller that is not
commanding holds the newest state, and an activation ticks on it.

The envelope's latched stops (``runtime/safety_latch.py``, docs/safety.md): every tick is checked
after its torque is computed; at a stop the inputs that drove the arm are forgotten (as at a
deactivate), and every tick's command is the safe command (its outputs are still published)
until :meth:`Scheduler.resume_request`, after which the next tick holds the arm where it is (a
moving arm brought to rest within the join limits), or joins an input received meanwhile.
A tick whose computation raises (the control loop, the envelope, the reference source, the
core) is such a stop too (``tick_error``): its answer is the safe command at its state, one error
line has the traceback, and the node goes on (docs/safety.md "A tick that fails").
ROS-free: raw messages are opaque to it, the port decodes them.
"""

from __future__ import annotations

import time
import traceback
from typing import Protocol

from . import driver_rate as D
from . import tick_rules
from . import watchdog as W
from .safety_latch import describe_error
from .state_intake import StatePeriod, peek_stamp_ns
from .status import ControllerStatus, LifecycleStatus
from .stop_ramp import StopRamp

#: Lockstep: while a tick waits for its wrench, the wrench reader is checked this often (wall).
WRENCH_POLL = 0.0005
#: Period (wall, steady clock) of the watchdog and graph checks in the real-time modes.
WATCHDOG_PERIOD = 0.01
#: Lockstep's watchdog only logs: 10 Hz is plenty (each wake-up of the process costs CPU).
LOCKSTEP_WATCHDOG_PERIOD = 0.1
#: Lockstep: a wait (for a state, a wrench, the reference) is reported after this much wall time.
LOCKSTEP_WAIT_WARNING = 2.0
#: Realtime mode: between ticks, a state counts as alive at most once per this much stamp time.
ALIVE_STEP_NS = 1_000_000
#: Assumed integration step (ns) for the "minus half a step" tolerance of the lockstep rule.
INTEGRATION_STEP_NS = 40_000


#: Exceptions a failed tick does not catch (by class name: rclpy's, this layer is ROS-free);
#: KeyboardInterrupt and SystemExit are no Exception, never caught either.
NOT_CAUGHT = ("ExternalShutdownException",)


def _reraise_shutdown(exc):
    """Raise ``exc`` again when it ends the process rather than a tick."""
    if any(cls.__name__ in NOT_CAUGHT for cls in type(exc).__mro__):
        raise exc


class Port(Protocol):
    """What a scheduler asks of the node; ``raw``: a serialized message, opaque here."""

    wrench_topic: str

    def now_ns(self) -> int: ...  # the node clock
    def state_stamp(self, raw) -> int | None: ...  # header stamp (None: rejected, logged)
    def decode_state(self, raw): ...  # (names, positions, velocities) | None (logged)
    def decode_wrench(self, raw): ...  # (frame_id, force, torque, stamp ns) | None (logged)
    def take_state(self): ...  # timer mode: the newest raw state since the last take, or None
    def state_sequence(self) -> int | None: ...  # timer: its writer's publication number
    def take_wrench(self): ...  # (raw, stamp) of the newest wrench since the last take, or None
    def wrench_publishers(self) -> int: ...
    def command_matched(self) -> bool: ...  # a subscriber of the command is matched
    def publish_command(self, command, stamp_ns: int): ...  # the command and its stamped record
    def resend_command(self, command): ...  # the command again, not its record
    def publish_outputs(self, result, stamp_ns: int): ...  # the /idic/* outputs of a tick
    def publish_status(self, status): ...
    def start_wrench_retry(self): ...  # call on_wrench_retry every WRENCH_POLL s ...
    def stop_wrench_retry(self): ...  # ... until this


class Scheduler:
    """What the three modes share: the tick itself, the watchdog's reports, the status."""

    mode = ""
    watchdog_period = WATCHDOG_PERIOD
    reference_wait = False

    def __init__(self, runtime, port, sim_time: bool, clock=time.monotonic,
                 perf=time.perf_counter, active=True):
        self.rt, self.port = runtime, port
        self.logger, self.log = runtime.logger, runtime.log
        self.sim_time = bool(sim_time)
        self._wall, self._perf = clock, perf
        self.wrench_raw = self.wrench_stamp = None  # the newest wrench taken
        self.wrench_publishers = 0
        self.status = ControllerStatus(self.mode, self.reference_wait)
        self.active = bool(active)  # commanding (lifecycle: active)
        self.ramp = None  # deactivated: the StopRamp still sending the safe command
        self.commanded = False  # a command was sent since the activation
        self.view = LifecycleStatus(self.status, "active" if self.active else "inactive",
                                    runtime.latch)

    @property
    def commanding(self) -> bool:
        """Active, or deactivated and still sending the stop ramp's safe commands."""
        return self.active or self.ramp is not None

    # ------------------------------------------------------------------ lifecycle

    def activate(self):
        """Start commanding: the next valid state is the first of a new activation
        (:meth:`ControllerRuntime.activate`); a stop ramp still running ends."""
        self.ramp = None
        self.active, self.commanded = True, False
        self.rt.activate()
        self.status.set(state_input="none")
        self.view.set_state("active")
        self.port.publish_status(self.view)
        self._activated()

    def deactivate(self, stop_ramp_time: float):
        """Stop commanding: the reference, a streamed target and a wrench reference are
        forgotten; if anything was commanded since the activation, the safe command for
        ``stop_ramp_time`` s, then none."""
        self.active = False
        self._forget_inputs()
        self.view.set_state("inactive")
        kind = self.rt.safe.kind
        if self.commanded:
            self.ramp = StopRamp(stop_ramp_time, self._ramp_start_ns())
            self.logger.info(
                f"deactivating: the safe command ({kind}) for {stop_ramp_time:g} s "
                f"(stop_ramp_time, {self._ramp_clock}), then no command")
            self.view.stopping_s = float(stop_ramp_time)
        else:
            self.logger.info("deactivated: nothing was commanded since the activation")
        self.port.publish_status(self.view)
        self._deactivated()

    def _forget_inputs(self):
        """The reference, a streamed target and a wrench reference are dropped (a deactivate,
        a stop of the envelope): the next tick holds the arm where it is."""
        self.rt.source.forget()
        self.rt.force_reference.clear()
        self.status.set(reference="none", source="reference")

    def _ramp_start_ns(self):
        """The stop's start on its clock, None: its first tick (lockstep)."""
        return int(round(self._watch_time() * 1e9))

    _ramp_clock = "the watchdog's clock"

    def _activated(self):
        """What the mode does at an activation (lockstep: tick the held state)."""

    def _deactivated(self):
        """What the mode does at once when a stop ramp starts (lockstep: answer a waiting tick)."""

    def _safe_tick(self, q, dq, stamp):
        """A stop ramp's tick: the safe command at (q, q'), no torque computed."""
        rt = self.rt
        rt.apply_staged()
        command = rt.safe_command(0.0, q, dq)
        self.port.publish_command(command, stamp)
        self.ramp.sent()
        self._sent(command, stamp)

    def _end_stop(self):
        """The stop ramp is over: nothing is commanded until the next activation."""
        ramp, self.ramp = self.ramp, None
        self.logger.info(
            f"stopped: {ramp.commands} safe command(s) over {ramp.duration_ns * 1e-9:g} s "
            "(stop_ramp_time); no command until the next activation")
        self.view.stopping_s = None
        self.port.publish_status(self.view)

    # ------------------------------------------------------------------ inputs

    def _stamp(self, raw):
        stamp = peek_stamp_ns(raw)
        return stamp if stamp is not None else self.port.state_stamp(raw)

    def _accept(self, raw):
        """(q, dq) of a raw state, or None (rejected); the first valid one changes the status.
        The intake raising is a tick_error: the tick goes on at the last valid state."""
        try:
            state = self.rt.accept_state(self.port.decode_state(raw))
        except Exception as exc:
            self._step_failed(self._stamp(raw), exc)
            return None if self.rt.q is None else (self.rt.q, self.rt.dq)
        if state is not None and self.status.state_input == "none":
            self._set_status(state_input="valid")
        return state

    def _poll_wrench(self):
        """Take the newest wrench sample (if any came since the last look) with its stamp."""
        taken = self.port.take_wrench()
        if taken is not None:
            self.wrench_raw, self.wrench_stamp = taken

    def _newest_wrench(self):
        """The newest wrench a real-time tick uses (None: no force feedback or none yet)."""
        if not self.rt.use_force_feedback:
            return None
        self._poll_wrench()
        return self.wrench_raw

    def on_reference(self, reference, start_ns: int):
        """A valid reference (start time ``start_ns``) replaces the active one."""
        self.rt.source.set_reference(reference, start_ns)
        self.logger.info(
            f"reference: {len(reference.times)} points over {reference.duration:.3f} s, "
            f"start time {start_ns * 1e-9:.6f} s")
        self._set_status(reference="received")

    # ------------------------------------------------------------------ ticks

    def _tick(self, q, dq, stamp, wrench, arrival, horizon=0):
        rt, port, latch = self.rt, self.port, self.rt.latch
        try:  # the computation; a failure of it is a latched stop (docs/safety.md)
            rt.apply_staged()
            if latch.take_rejoin():  # resumed since the last tick: from where the arm is
                rt.rejoin()
            f = (rt.force(port.decode_wrench(wrench), q, stamp) if wrench is not None
                 else rt.zero_m)
            result = rt.loop.tick(q, dq, f, stamp, horizon)
            trip = latch.check(f, q, dq, stamp)  # the measured state and force of this tick
            if latch.stopped:  # the tick goes on (its outputs are published), not its torque
                result.command = rt.safe_command(0.0, q, dq)
        except Exception as exc:  # not KeyboardInterrupt, SystemExit (BaseException)
            self._failed_tick(q, dq, stamp, exc)
            return
        port.publish_command(result.command, stamp)
        self.commanded = True
        latency = self._sent(result.command, stamp)
        if result.out is not None:
            port.publish_outputs(result, stamp)
        if result.switch is not None:  # after the command: the status is not on its way
            self._set_status(source=result.switch.source)
        try:
            rt.report(result, stamp, arrival, latency)
            if trip is not None:  # what drove the arm is forgotten, as at a deactivate
                self._forget_inputs()
                self.logger.error(f"{latch.describe()}: commanding the safe command "
                                  f"({rt.safe.kind}) until ~/resume; the reference, targets and "
                                  "wrench reference are dropped")
        except Exception as exc:  # its command is out: the stop acts from the next tick
            trip = self._tick_error(stamp, exc, " from the next tick (this tick's was sent)")
        if trip is not None:
            port.publish_status(self.view)

    # ------------------------------------------------------------------ a tick that fails

    def _failed_tick(self, q, dq, stamp, exc):
        """The tick's computation raised ``exc``: a latched stop (``tick_error``), and this
        tick's answer is the safe command at its state (lockstep: the simulator gets it)."""
        trip = self._tick_error(stamp, exc, "")
        try:
            command = self.rt.safe_command(0.0, q, dq)
        except Exception as again:
            _reraise_shutdown(again)
            self.log("safe-command-error", "error", (
                f"the safe command ({self.rt.safe.kind}) raised too "
                f"({describe_error(again)}): zero torque"))
            self.rt.shaper.last[:] = 0.0  # a computed command after the resume ramps from 0
            command = [0.0] * len(self.rt.joints)
        self.port.publish_command(command, stamp)
        self.commanded = True
        self._sent(command, stamp)
        if trip is not None:
            self.port.publish_status(self.view)

    def _step_failed(self, stamp, exc):
        """A step on the way to the tick at ``stamp`` (the intake, a restart, a resume after a
        stale period) raised: the tick_error stop; the tick goes on, its command the safe one."""
        if self._tick_error(stamp, exc, "") is not None:
            self.port.publish_status(self.view)

    def callback_failed(self, name: str, exc: BaseException):
        """A callback other than a tick's (the watchdog, an input, a service: ``name``) raised
        ``exc``: the ``callback_error`` stop, as a tick's (docs/safety.md, "A callback that
        fails"): the safe command from the next tick until ~/resume, the node goes on."""
        _reraise_shutdown(exc)
        last = self.rt.latch.last_tick_ns
        trip = self._tick_error(0 if last is None else last, exc, " from the next tick",
                                "callback_error", name)
        if trip is not None:
            self.port.publish_status(self.view)

    def _tick_error(self, stamp, exc, when, reason="tick_error", what=None):
        """Latch ``exc`` of the tick at ``stamp`` (or of ``what``, ``reason`` callback_error) as
        a stop (the Trip; None: stopped before, the safe command goes on): the inputs that drove
        the arm are dropped, one error line with the traceback; a failure while stopped is
        logged throttled."""
        _reraise_shutdown(exc)
        rt, latch = self.rt, self.rt.latch
        trip = latch.fail(stamp, exc, reason, what)
        if trip is None:
            what = f"the {what} callback" if what else f"the tick at {stamp * 1e-9:.6f} s"
            self.log(reason.replace("_", "-"), "error", (
                f"{what} raised {describe_error(exc)} "
                f"({latch.describe()}): the safe command ({rt.safe.kind})"))
            return None
        dropped = "the reference, targets and wrench reference are dropped"
        try:
            self._forget_inputs()
        except Exception as again:
            _reraise_shutdown(again)
            dropped = f"dropping the inputs raised too ({describe_error(again)})"
        trace = "".join(traceback.format_exception(exc)).rstrip()
        self.logger.error(f"{latch.describe()}: commanding the safe command ({rt.safe.kind})"
                          f"{when} until ~/resume; {dropped}\n{trace}")
        return trip

    # ------------------------------------------------------------------ stop and resume

    def stop_request(self) -> tuple:
        """~/stop (docs/safety.md): (True, message); the safe command from the next tick."""
        message = self.rt.latch.request_stop()
        self.logger.warn(f"~/stop: {message}")
        return True, message

    def resume_request(self) -> tuple:
        """~/resume: (resumed, message); the next tick joins from where the arm is."""
        resumed, message = self.rt.latch.resume()
        self.logger.info(f"~/resume: {message}")
        if resumed:
            self.port.publish_status(self.view)
        return resumed, message

    def _sent(self, command, stamp):
        """After a tick's command is published: its latency (ns), None when not measured."""

    def _restart(self, last, stamp):
        try:
            self.rt.restart(
                f"state time went back ({last * 1e-9:.6f} s -> {stamp * 1e-9:.6f} s)")
        except Exception as exc:
            self._step_failed(stamp, exc)

    # ------------------------------------------------------------------ watchdog

    def on_watchdog(self):
        """Every ``watchdog_period`` s (steady clock): reports, then :meth:`_guard`."""
        publishers = self.port.wrench_publishers()
        if publishers != self.wrench_publishers:
            self.wrench_publishers = publishers
            waits = publishers and self.mode == "lockstep" and self.rt.use_force_feedback
            self.logger.info(
                f"{publishers} publisher(s) on {self.port.wrench_topic}"
                + (": lockstep ticks wait for the wrench with their stamp" if waits else ""))
            self._set_status(wrench_publishers=publishers)
        self.rt.check_pauses()
        wall = self._wall()
        self._report_waits(wall)
        last = self.rt.last_state_wall
        quiet = last is not None and wall - last >= LOCKSTEP_WAIT_WARNING and self.commanding
        if quiet and (self.mode == "lockstep" or self.sim_time):
            # sim time: a paused (or dead) simulator is not a fault, its time does not move
            # and nothing measured on the wall clock may change the run: warn only
            self.log("sim-time-quiet", "warn", (
                f"no JointState for {wall - last:.1f} s (wall); on sim time "
                "the arm waits with the simulator, nothing is commanded"))
        self._guard()

    def _report_waits(self, wall):
        """Warnings about waits of the mode's own (lockstep: the held first tick)."""

    def _guard(self):
        """What the mode does about its input at each watchdog call (lockstep: nothing)."""

    def stop(self):
        """On Ctrl-C / SIGTERM (lockstep: nothing; the simulator waits for its own ticks)."""

    def _watch_time(self) -> float:
        """The watchdog's clock (s): steady wall time on a real arm; with use_sim_time the node
        clock, so that a simulator that stalls (its time stands still) is not stale."""
        if self.sim_time:
            return self.port.now_ns() * 1e-9
        return self._wall()

    def _set_status(self, **fields):
        if self.status.set(**fields):
            self.port.publish_status(self.view)


class LockstepScheduler(Scheduler):
    """``mode: lockstep``: one tick per tick state, its wrench waited for (module docstring)."""

    mode = "lockstep"
    watchdog_period = LOCKSTEP_WATCHDOG_PERIOD

    def __init__(self, runtime, port, sim_time, wait_for_reference=False, **clocks):
        # wait_for_reference: no tick before the first valid reference; the newest state
        # meanwhile (raw, stamp, arrival) is computed when the reference arrives
        self.reference_wait = bool(wait_for_reference)
        super().__init__(runtime, port, sim_time, **clocks)
        self.rule = tick_rules.LockstepTickRule(runtime.period_ns, INTEGRATION_STEP_NS)
        self.held, self.held_since = None, None
        self.cached = None  # the last tick's command, for re-sends
        self.pending = None  # the tick waiting for its wrench: (q, dq, stamp, arrival, wall)

    def on_state(self, raw):
        arrival = self._perf()
        self.rt.stats.states += 1
        stamp = self._stamp(raw)
        if stamp is None:
            return
        self.rt.last_state_wall = self._wall()  # for a warning only
        self._state(raw, stamp, arrival)

    def _state(self, raw, stamp, arrival):
        if self.reference_wait or not self.commanding:
            # wait_for_reference: the first tick needs the path; not active: an activation
            # ticks on the newest state (the simulator waits at it meanwhile)
            if self.held is None:
                self.held_since = self._wall()
            self.held = (raw, stamp, arrival)
            return
        rt, port, rule = self.rt, self.port, self.rule
        decision = rule.decide(stamp)
        if decision == tick_rules.IGNORE:
            return
        if decision == tick_rules.RESEND:
            if self.cached is not None:
                port.resend_command(self.cached)
                rule.resent(port.command_matched())
            return
        state = self._accept(raw)
        if state is None:
            return
        if decision == tick_rules.RESTART:
            self._restart(rule.last, stamp)
        elif rule.last is not None and stamp - rule.last > rt.wrench.max_age_ns:
            # a gap in sim time (a simulator that ran periods without us): the arm moved on
            rt.source.resume(after_stale=True)
            self.logger.warn(f"no tick for {(stamp - rule.last) * 1e-9:.3f} s of state time")
        self._cancel_pending()
        if not self.active:  # the stop ramp: the safe command needs no wrench
            if self.ramp.covers(stamp):
                self._safe_tick(state[0], state[1], stamp)
            else:
                self._end_stop()
                self.held, self.held_since = (raw, stamp, arrival), self._wall()
            return
        if rt.use_force_feedback and port.wrench_publishers() > 0:
            self._poll_wrench()
            if self.wrench_stamp is None or self.wrench_stamp < stamp:
                # published before the state, on another topic: it may still be on its way
                self.pending = (state[0], state[1], stamp, arrival, self._wall())
                rule.wait(stamp)
                rt.stats.wrench_waits += 1
                port.start_wrench_retry()
                return
            wrench = self.wrench_raw
        else:
            wrench = None
        self._tick(state[0], state[1], stamp, wrench, arrival)

    def on_wrench_retry(self):
        """The tick waits for the wrench with its stamp for as long as a publisher exists."""
        pending = self.pending
        if pending is None:
            self.port.stop_wrench_retry()
            return
        q, dq, stamp, arrival, since = pending
        self._poll_wrench()
        if self.wrench_stamp is not None and self.wrench_stamp >= stamp:
            if self.wrench_stamp > stamp:
                self.log("wrench-late", "warn", (
                    f"no wrench stamped {stamp * 1e-9:.6f} s arrived before one stamped "
                    f"{self.wrench_stamp * 1e-9:.6f} s; using the newer one"))
            wrench = self.wrench_raw
        elif self.port.wrench_publishers() == 0:
            self.log("wrench-gone", "warn",
                     f"the wrench publisher is gone while the tick at {stamp * 1e-9:.6f} s "
                     "waited for its WrenchStamped: f = 0")
            wrench = None
        else:
            waited = self._wall() - since
            if waited >= LOCKSTEP_WAIT_WARNING:
                self.log("wrench-wait", "warn", (
                    f"the tick at {stamp * 1e-9:.6f} s has waited {waited:.1f} s (wall) for its "
                    "WrenchStamped; still waiting (lockstep never gives up on a live publisher)"))
            return
        self._cancel_pending()
        self._tick(q, dq, stamp, wrench, arrival)

    def _cancel_pending(self):
        if self.pending is not None:
            self.pending = None
            self.port.stop_wrench_retry()

    def _sent(self, command, stamp):
        self.cached = command
        self.rule.done(stamp, self.port.command_matched())

    def on_reference(self, reference, start_ns):
        super().on_reference(reference, start_ns)
        if self.reference_wait:
            # the state that waited for the path (the simulator does not move meanwhile) ticks
            # now, or at the activation
            self.reference_wait = False
            self._set_status(holding_for_reference=False)
            if self.active:
                self._tick_held()

    def _tick_held(self):
        held, self.held = self.held, None
        if held is not None:
            self._state(*held)

    _ramp_clock = "sim time of the tick stamps"

    def _ramp_start_ns(self):
        return None  # the first tick after the request

    def _activated(self):
        if not self.reference_wait:
            self._tick_held()

    def _deactivated(self):
        if self.pending is not None:  # the tick waiting for its wrench: the safe command or none
            q, dq, stamp = self.pending[:3]
            self._cancel_pending()
            if self.ramp is not None:
                self.ramp.covers(stamp)
                self._safe_tick(q, dq, stamp)

    def _report_waits(self, wall):
        if (self.held is not None and self.reference_wait and self.active
                and wall - self.held_since >= LOCKSTEP_WAIT_WARNING):
            self.log("reference-wait", "warn", (
                f"the first tick (state at {self.held[1] * 1e-9:.6f} s) has waited "
                f"{wall - self.held_since:.1f} s (wall) for /idic/reference (wait_for_reference); "
                "still waiting"))


class SupervisedScheduler(Scheduler):
    """The real-time modes: stale input gets the safe command, and so does the end."""

    def _accept(self, raw):
        """A real-time mode's state: a valid one after a stale period resumes control."""
        state = super()._accept(raw)
        rt = self.rt
        if state is not None and rt.watchdog.alive(self._watch_time()):
            try:
                rt.source.resume(after_stale=True)
            except Exception as exc:
                self._step_failed(self._stamp(raw), exc)
            rt.state_period.reset()  # the silence was not a driver period
            self.logger.info("valid JointState again: control resumed")
            self._set_status(state_input="valid")
        return state

    def _guard(self):
        """The safe command while the input is stale (at every check); deactivated, the end
        of the stop ramp (with one safe command if no tick came during it)."""
        rt = self.rt
        now = self._watch_time()
        if not self.active:
            ramp = self.ramp
            if ramp is not None and ramp.over(int(round(now * 1e9))):
                if ramp.commands == 0 and rt.q is not None:
                    rt.apply_staged()
                    self.port.publish_command(rt.safe_command(rt.watchdog.silence_s(now)),
                                              self.port.now_ns())
                    ramp.sent()
                self._end_stop()
            return
        status = rt.watchdog.check(now, rt.state_period.period_ns)
        if status not in (W.STALE, W.STILL_STALE):
            return
        rt.apply_staged()
        elapsed = rt.watchdog.silence_s(now)
        withheld = self._withholding()
        if status == W.STALE:
            self.log("stale", "warn", (
                f"no valid JointState for {elapsed:.3f} s (stale timeout "
                f"{rt.watchdog.timeout_s(rt.state_period.period_ns):.3f} s): "
                + ("nothing was commanded, none now" if withheld else
                   f"commanding the safe command ({rt.safe.kind})")))
        if not withheld:
            # every check while stale: drivers that time out a command need it repeated
            self.port.publish_command(rt.safe_command(elapsed), self.port.now_ns())
        self._set_status(state_input="stale")

    def _withholding(self) -> bool:
        """Nothing commanded since the activation, and nothing to be (the driver-rate check)."""
        return not self.commanded and self.rt.driver_rate.verdict in (D.MEASURING, D.TOO_SLOW)

    def _driver_period(self):
        """The StatePeriod the driver-rate check reads (None: the rate is not measurable)."""
        return self.rt.state_period

    def _withheld(self, q, dq, stamp, age_ns) -> bool:
        """The driver-rate check at a tick: True when the tick commands nothing of its own
        (measuring, or the driver too slow for the gains: no command, or the safe command once
        something was commanded since the activation); ``age_ns``: how old its state is."""
        rt = self.rt
        rt.apply_staged()  # a max_driver_period set meanwhile counts now
        check, period = rt.driver_rate, self._driver_period()
        if period is None or self.sim_time:
            if check.verdict != D.UNCHECKED and check.max_period_ns > 0:
                check.verdict = D.UNCHECKED
                if self.sim_time:  # e.g. bringup's: 250 Hz state copies, commands every 1 ms
                    self.logger.info("on sim time (a simulator, whose states need not come at the "
                                     "rate it applies commands): max_driver_period not checked")
                else:
                    self.logger.warn("the driver's state period is not measurable here (no "
                                     "publication sequence numbers): max_driver_period not "
                                     "checked")
            check.verdict = D.UNCHECKED
            self._set_status(driver_rate=D.UNCHECKED)
            return False
        before = check.verdict
        verdict = check.judge(period, age_ns)
        if verdict in (D.OK, D.UNCHECKED):
            if before == D.TOO_SLOW:
                self.logger.info(f"{check.reason(period)}: commanding again")
                if self.commanded:  # from where the arm is now, as after a stale input
                    rt.source.resume(after_stale=True)
            self._set_status(driver_rate=verdict)
            return False
        if verdict == D.MEASURING:
            self._set_status(driver_rate=verdict)
            return True
        action = (f"commanding the safe command ({rt.safe.kind})" if self.commanded
                  else "no command (the arm gets none)")
        if before != D.TOO_SLOW:
            self._set_status(driver_rate=verdict, driver_reason=f"{check.reason(period)}; {action}")
        self.log("driver-too-slow", "error", (
            f"driver too slow for the gains: {check.reason(period)}; {action} "
            "(a faster driver, or gains checked for this delay and max_driver_period raised: "
            "docs/real_arm.md)"))
        if self.commanded:
            self.port.publish_command(rt.safe_command(0.0, q, dq), stamp)
        return True

    def stop(self):
        """On Ctrl-C / SIGTERM: a real-time controller's last command is the safe one (the
        driver keeps applying the last command it got); not commanding: nothing."""
        rt = self.rt
        if rt.q is None or not self.commanding or self._withholding():
            return
        rt.apply_staged()
        elapsed = rt.watchdog.silence_s(self._watch_time())
        self.port.publish_command(rt.safe_command(elapsed), self.port.now_ns())
        self.logger.info(
            f"stopping: the last command is the safe command ({rt.safe.kind})")

    def _ramp_tick(self, q, dq, stamp):
        """A deactivated real-time tick: the safe command while the ramp lasts (its clock is
        the watchdog's), then the end of the stop."""
        if self.ramp.covers(int(round(self._watch_time() * 1e9))):
            self._safe_tick(q, dq, stamp)
        else:
            self._end_stop()

    def _latency(self, state_stamp):
        """The measured state-to-command latency (ns), None on sim time (on /clock, one
        message per tick, a latency is not measurable)."""
        if self.sim_time:
            return None
        latency = self.port.now_ns() - state_stamp
        self.rt.record_latency(latency)
        return latency


class RealtimeScheduler(SupervisedScheduler):
    """``mode: realtime``: a tick on each control-period crossing of the stamps."""

    mode = "realtime"

    def __init__(self, runtime, port, sim_time, **clocks):
        super().__init__(runtime, port, sim_time, **clocks)
        self.rule = tick_rules.PeriodCrossingTickRule(runtime.period_ns)
        self.alive_stamp = -(1 << 62)  # stamp of the last state that counted as alive

    def on_state(self, raw):
        arrival = self._perf()
        rt = self.rt
        rt.stats.states += 1
        if not self.commanding:
            return
        stamp = self._stamp(raw)
        if stamp is None:
            return
        period, rule = rt.state_period, self.rule
        period.count(stamp)
        tolerance = (period.period_ns or 0) // 2
        decision = rule.decide(stamp, tolerance)
        if decision == tick_rules.IGNORE:
            alive = rt.input_valid and not rt.watchdog.stale
            if alive and stamp - self.alive_stamp >= ALIVE_STEP_NS:
                # the driver is alive (only tick states are validated; its last one was valid):
                # a controller that lags behind its states is not misled into a stale period
                self.alive_stamp = stamp
                rt.watchdog.last_alive = self._watch_time()
            return
        state = self._accept(raw)
        if state is None:
            return
        restart = decision == tick_rules.RESTART
        if restart:
            self._restart(rule.last, stamp)
        period.update(stamp)
        rule.done(stamp, tolerance, restart)
        if not self.active:
            self._ramp_tick(state[0], state[1], stamp)
            return
        if self._withheld(state[0], state[1], stamp, self.port.now_ns() - stamp):
            return
        wrench = self._newest_wrench()
        horizon = (rt.latency.horizon_ns(rt.command_delay_ns, rt.period_ns)
                   if rt.latency_compensation else 0)
        self._tick(state[0], state[1], stamp, wrench, arrival, horizon)

    def _sent(self, command, stamp):
        return self._latency(stamp)

    def _activated(self):
        self.rule = tick_rules.PeriodCrossingTickRule(self.rt.period_ns)
        self.alive_stamp = -(1 << 62)
        self._set_status(driver_rate=D.MEASURING)


class TimerScheduler(SupervisedScheduler):
    """``mode: timer``: a ``control_rate`` timer on the node clock ticks on the newest state."""

    mode = "timer"

    def __init__(self, runtime, port, sim_time, **clocks):
        super().__init__(runtime, port, sim_time, **clocks)
        self.taken_stamp = None  # stamp of the state last taken
        # the driver's period for the driver-rate check: the reader keeps the newest state only,
        # the writer's sequence numbers say how many were published between two taken
        self.published = StatePeriod(complete=True)
        self.taken_sequence = None
        self.sequenced = True  # the RMW gives sequence numbers

    def _take_state(self):
        """The newest state in the reader, validated (it counts as alive)."""
        raw = self.port.take_state()
        if raw is None:
            return
        stamp = self._stamp(raw)
        # a state re-sent with an old stamp is not fresh: it does not count as alive
        if stamp is not None and stamp != self.taken_stamp:
            self.taken_stamp = stamp
            self.rt.stats.states += 1
            if self._accept(raw) is not None:
                self.rt.state_period.count(stamp)
                self.rt.state_period.update(stamp)
                self._count_published(stamp)

    def _count_published(self, stamp):
        sequence = self.port.state_sequence()
        last, self.taken_sequence = self.taken_sequence, sequence
        if sequence is None or sequence <= 0:
            self.sequenced = False
            return
        if last is None or sequence <= last:  # the first, or another (a restarted) writer
            self.published.reset()
        else:
            self.published.add(stamp, sequence - last)
        self.published.update(stamp)

    def _driver_period(self):
        return self.published if self.sequenced else None

    def on_timer(self):
        if not self.commanding:
            return
        self._take_state()
        rt = self.rt
        if rt.q is None or rt.watchdog.stale:
            return
        if not self.active:
            self._ramp_tick(rt.q, rt.dq, self.port.now_ns())
            return
        now = self.port.now_ns()
        if self._withheld(rt.q, rt.dq, now, now - self.taken_stamp):
            return
        wrench = self._newest_wrench()
        self._tick(rt.q, rt.dq, self.port.now_ns(), wrench, self._perf())

    def _sent(self, command, stamp):
        return self._latency(self.taken_stamp)  # the state the tick used, not the tick time

    def _guard(self):
        if self.commanding:
            self._take_state()  # a state waiting in the reader is not a stale input
        super()._guard()

    def _activated(self):
        self.taken_stamp = None
        self.published.forget()
        self.taken_sequence, self.sequenced = None, True
        self._set_status(driver_rate=D.MEASURING)


SCHEDULERS = {cls.mode: cls for cls in (LockstepScheduler, RealtimeScheduler, TimerScheduler)}


def make_scheduler(mode, runtime, port, sim_time, wait_for_reference=False, **clocks):
    """The scheduler of ``mode``; ``wait_for_reference`` counts in lockstep only."""
    if mode == "lockstep":
        return LockstepScheduler(runtime, port, sim_time, wait_for_reference, **clocks)
    return SCHEDULERS[mode](runtime, port, sim_time, **clocks)
