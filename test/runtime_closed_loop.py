"""The controller runtime (ROS-free) against the core simulator, tick by tick as in lockstep (no
tests here; imported by the closed-loop unit tests of the robust options and the payload).

:func:`make_runtime` builds a :class:`~ddarm_idic.runtime.controller_runtime.ControllerRuntime`
for any arm from the parameters' defaults (sized for the arm: torque limits = the URDF's,
hold damping, B_d and K_d of m values) and ``overrides``; :func:`run` drives it against an
:class:`~ddarm_idic.core.simulation.ArmSimulator` the way the lockstep scheduler does (staged
parameters, the F/T reading of ``wrench_frame``, the tick, the command held over the period).
:func:`sampled` is a reference as the trajectory node sends it (points at 250 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.reference import SampledReference
from ddarm_idic.runtime.controller_runtime import ControllerRuntime
from ddarm_idic.runtime.gain_staging import GainStaging
from ddarm_idic.contract.controller import controller_parameters

PERIOD_NS = 4_000_000  # 250 Hz
SUBSTEPS = 100  # 25 kHz


class Logger:
    def __init__(self):
        self.lines = []

    def info(self, text):
        self.lines.append(("info", text))

    def warn(self, text):
        self.lines.append(("warn", text))

    def error(self, text):
        self.lines.append(("error", text))

    def text(self, level=None) -> str:
        return "\n".join(t for lv, t in self.lines if level is None or lv == level)


def make_runtime(arm, logger=None, **overrides) -> ControllerRuntime:
    joints = list(arm.joint_names)
    limits = arm.effort_limits.tolist()
    specs = controller_parameters(arm, joints, limits, lambda v: None)
    values = {spec.name: spec.default for spec in specs}
    values.update(torque_limits=limits, hold_damping=[1.0] * arm.n,
                  Bd=[60.0] * arm.m, Kd=[900.0] * arm.m)
    values.update(overrides)
    return ControllerRuntime(arm, joints, np.arange(arm.n), values, values["controller_law"],
                             values["controller_law"], PERIOD_NS, logger or Logger(),
                             GainStaging())


def sampled(sample, duration: float, rate: float = 250.0) -> SampledReference:
    """A SampledReference of ``sample(t) -> (x, x', x'')`` at ``rate`` over [0, duration]."""
    times = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    points = [sample(t) for t in times]
    return SampledReference(times, *(np.array([p[j] for p in points]) for j in range(3)))


@dataclass
class Run:
    t: list = field(default_factory=list)
    q: list = field(default_factory=list)
    x: list = field(default_factory=list)  # the end-effector's task position rows
    command: list = field(default_factory=list)  # model order (joints = model order here)
    tau: list = field(default_factory=list)  # the core's torque before the limits
    error: list = field(default_factory=list)  # e of the tick (None: no torque computed)
    force: list = field(default_factory=list)  # f the tick used (task rows)
    sigma_min: list = field(default_factory=list)
    dx_Nd: list = field(default_factory=list)  # the null velocity reference (zeros: none)
    contact: list = field(default_factory=list)  # the simulator touched during the period

    def arrays(self):
        for name in ("t", "q", "x", "command", "tau", "force", "dx_Nd"):
            setattr(self, name, np.array(getattr(self, name)))
        return self


def run(runtime, sim, duration: float, reference=None, start_ns: int = 0, wrench_frame=None,
        changes=None) -> Run:
    """``duration`` s of lockstep ticks; ``reference`` (SampledReference) set before the first,
    starting at ``start_ns``; ``wrench_frame``: name of the frame whose F/T reading
    (:meth:`ArmSimulator.sensor_force`) is fed to the runtime (None: f = 0); ``changes``:
    {tick index: {parameter: value}} staged before that tick."""
    arm = runtime.arm
    if reference is not None:
        runtime.loop.targets.set_reference(reference, start_ns)
    fid = arm.frame_id(wrench_frame) if wrench_frame else None
    rec = Run()
    for k in range(int(round(duration * 1e9 / PERIOD_NS))):
        t_ns = k * PERIOD_NS
        if changes and k in changes:
            runtime.staging.stage(changes[k])
        runtime.apply_staged()
        q, dq = sim.q.copy(), sim.dq.copy()
        if fid is None:
            f = runtime.zero_m
        else:
            reading = (wrench_frame, tuple(sim.sensor_force(fid)), (0.0, 0.0, 0.0), t_ns)
            f = runtime.force(reading, q, t_ns)
        result = runtime.loop.tick(q, dq, f, t_ns)
        runtime.report(result, t_ns, runtime._perf(), None)
        command = np.asarray(result.command, dtype=float)
        sim.set_torque(command)
        touched = False
        for _ in range(SUBSTEPS):
            sim.step()
            touched = touched or bool(np.any(sim.force))
        rec.t.append(t_ns * 1e-9)
        rec.q.append(q)
        rec.x.append(end_effector_position(arm, q))
        rec.command.append(command)
        rec.tau.append(result.out.tau_unclipped if result.out is not None else command)
        rec.error.append(None if result.error is None else np.asarray(result.error))
        rec.force.append(np.array(f, dtype=float))
        rec.sigma_min.append(None if result.out is None else result.out.sigma_min)
        rec.dx_Nd.append(np.zeros(arm.r) if result.out is None else result.out.dx_Nd)
        rec.contact.append(touched)
    return rec.arrays()


def before_contact(rec: Run) -> np.ndarray:
    """Ticks before the first period in which the simulator touched the contact."""
    touched = np.flatnonzero(rec.contact)
    end = touched[0] + 1 if touched.size else len(rec.t)  # tick k's state precedes its period
    mask = np.zeros(len(rec.t), dtype=bool)
    mask[:end] = True
    return mask


def at_limit(rec: Run, limits, margin: float = 1e-9) -> np.ndarray:
    """Ticks at which some joint's torque (before the clip) is at or beyond its limit."""
    return (np.abs(rec.tau) >= np.asarray(limits) - margin).any(axis=1)
