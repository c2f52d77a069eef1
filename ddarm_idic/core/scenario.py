"""ROS-free closed-loop run of the paper's scenario (section 5), and of its Panda analogue.

The arm starts at rest in the initial configuration, the controller runs at
250 Hz on the state sampled at each control tick, its torque is held over the
4 ms period while the simulator integrates 100 steps of 40 us (25 kHz), and the
end-effector follows the quintic circle into the wall at x = 0.65 m.  The
controller runs the law ``ScenarioConfig.law``: IDIC by default, or any of
:data:`ddarm_idic.core.laws.LAWS` (``compare`` runs them all).

A driver and a model that differ from that (``sweep``, docs/tuning.md), all off by default:
``command_delay`` (each command acts that long after the state it was computed from,
rounded to integration steps), ``latency_compensation`` (the state predicted to
t + min(command_delay, period) by a predictor the caller passes, the reference sampled
there, as the node's realtime mode on sim time), ``torque_limits`` (the controller's clip)
and a plant that is not the controller's model (``link_mass_scale``, ``payload_mass``:
:func:`ddarm_idic.core.model.with_inertia_changes`).

:func:`panda_scenario` is the same experiment on the 7-joint Franka Panda (vertical,
gravity on) with a position (m = 3, r = 4) or pose (m = 6, r = 1) task: a circle of
radius 0.15 m in the vertical plane x = 0.45 m in front of the robot, the hand pointing
down, and a table (a horizontal contact plane) 0.12 m below the circle's centre that the
tool centre point presses on over the lowest part of the circle (the reference goes
3 cm below the surface, as the paper's goes 5 cm behind its wall: the same 0.8 ratio of
wall distance to radius).
"""

from __future__ import annotations

import collections
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .contact import ContactPlane, Wall
from .controller import IdicController
from .initial import DEFAULT_SEED, initial_configuration
from .kinematics import end_effector_pose, jacobian
from .laws import DEFAULT_LAW, ImpedanceGains, TaskReference
from .model import ArmModel, with_inertia_changes
from .objectives.manipulability import manipulability
from .payload import Payload, with_payload
from .task import task_error
from .simulation import ArmSimulator
from .trajectory import CirclePath, SpatialCircle


@dataclass
class ScenarioConfig:
    control_rate: float = 250.0  # Hz (paper section 5)
    substeps: int = 100  # integration steps per control period: 25 kHz
    duration: float = 6.0  # s of simulated time
    gains: ImpedanceGains = field(default_factory=ImpedanceGains)
    law: str = DEFAULT_LAW  # the control law, one of ddarm_idic.core.laws.LAWS
    # older spelling of the law: "inertia" (idic) or "identity" (identity_weighting);
    # with the default law it picks the law, else it must be the law's metric
    weighting: str | None = None
    path: CirclePath | SpatialCircle = field(default_factory=CirclePath)
    wall: Wall | ContactPlane | None = field(default_factory=Wall)
    integrator: str = "semi_implicit_euler"
    basis: str = "euclidean"  # V^T V = I (paper) or "weighted" (V^T W V = I)
    objective: str = "manipulability"
    # initial configuration: these joint positions, or the null-space optimum of the objective
    # at the path's start searched from initial_seed (None: the planar arm's DEFAULT_SEED)
    initial_joint_positions: tuple | None = None
    initial_seed: tuple | None = None
    initial_step: float = 2.0
    # the driver: s from a state's time to when the command computed from it acts (rounded to
    # integration steps; 0: at once, the lockstep simulator's); latency_compensation: predict
    # the state to t + min(command_delay, control period) (run_scenario's ``predictor``)
    command_delay: float = 0.0
    latency_compensation: bool = False
    torque_limits: tuple | None = None  # the controller's clip (N m); None: the URDF's
    # the plant, unknown to the controller: link inertias scaled, a point mass at the TCP (kg)
    link_mass_scale: float = 1.0
    payload_mass: float = 0.0
    # robust options of the controller (IdicController; 0: off) and a tool (core.payload):
    # declared to the controller's model, and carried by the simulated arm (its plant)
    singular_threshold: float = 0.0
    null_ramp_time: float = 0.0
    null_speed_limit: float = 0.0
    payload: Payload | None = None
    plant_payload: Payload | None = None

    def controller_law(self) -> str | None:
        """The ``law`` argument of the controller (None: let ``weighting`` choose)."""
        if self.weighting is not None and self.law == DEFAULT_LAW:
            return None
        return self.law

    @property
    def control_period(self) -> float:
        return 1.0 / self.control_rate

    @property
    def dt(self) -> float:
        return self.control_period / self.substeps

    @property
    def delay_steps(self) -> int:
        """command_delay in whole integration steps."""
        return int(round(self.command_delay / self.dt))

    @property
    def horizon(self) -> float:
        """s the controller predicts the state ahead: min(command_delay, period), or 0."""
        if not self.latency_compensation:
            return 0.0
        return min(self.delay_steps * self.dt, self.control_period)

    def check_driver(self):
        """ValueError unless the driver and plant fields are usable numbers."""
        if not (math.isfinite(self.command_delay) and 0.0 <= self.command_delay <= 1.0):
            raise ValueError(f"command delay must be in [0, 1] s, got {self.command_delay}")
        if not (math.isfinite(self.control_rate) and self.control_rate > 0.0):
            raise ValueError(f"control rate must be positive, got {self.control_rate}")
        steps = self.substeps
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ValueError(f"substeps must be a positive integer, got {self.substeps!r}")


@dataclass
class ScenarioResult:
    """Samples at every control tick (index k, time t[k]) plus the force at every sim step."""

    t: np.ndarray
    q: np.ndarray  # x, x_d: the position rows of the task; dx, dx_d, e, f: all m task rows
    dq: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    x_d: np.ndarray
    dx_d: np.ndarray
    dx_N: np.ndarray
    dx_Nd: np.ndarray
    manipulability: np.ndarray
    tau: np.ndarray
    f: np.ndarray  # contact force at the ticks (what the controller saw)
    t_sim: np.ndarray
    f_sim: np.ndarray  # contact force at every integration step
    wall_time: float
    e: np.ndarray | None = None  # task error e (eq. 20; log(R_d R^T) on orientation rows)
    position_rows: int | None = None  # how many of the m task rows are position rows
    q0: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        """|x_d - x| on the position rows at every tick."""
        return np.linalg.norm(self.x_d - self.x, axis=1)

    @property
    def orientation_error(self) -> np.ndarray:
        """|log(R_d R^T)| (rad) at every tick; zeros for a task without orientation rows."""
        if self.e is None or self.position_rows is None or self.e.shape[1] == self.position_rows:
            return np.zeros(len(self.t))
        return np.linalg.norm(self.e[:, self.position_rows:], axis=1)

    def contact_mask(self) -> np.ndarray:
        """Ticks at which the end-effector touches the wall."""
        return np.linalg.norm(self.f, axis=1) > 0.0

    def first_contact_time(self) -> float:
        touching = np.flatnonzero(np.linalg.norm(self.f_sim, axis=1) > 0.0)
        return float(self.t_sim[touching[0]]) if touching.size else float("inf")

    def max_free_motion_error(self) -> float:
        """max |x_d - x| over the ticks before the first contact."""
        before = self.t < self.first_contact_time()
        return float(self.error[before].max())

    def max_free_motion_orientation_error(self) -> float:
        """max |log(R_d R^T)| (rad) over the ticks before the first contact."""
        before = self.t < self.first_contact_time()
        return float(self.orientation_error[before].max())

    def peak_contact_force(self) -> float:
        return float(np.linalg.norm(self.f_sim, axis=1).max())


def task_reference(arm: ArmModel, path, t: float) -> TaskReference:
    """x_d, x_d', x_d'' (and R_d) of ``arm``'s task rows from ``path`` at time t: a planar
    :class:`CirclePath` gives the task coordinates as they are; a :class:`SpatialCircle`
    gives the pose, of which the task's rows are taken."""
    if isinstance(path, CirclePath):
        x_d, dx_d, ddx_d = path.sample(t)
        return TaskReference(x_d, dx_d, ddx_d)
    p, R, twist, twist_rate = path.sample_pose(t)
    axes = arm.task_axes
    return TaskReference(
        p[arm.position_axes], twist[axes], twist_rate[axes], R if arm.has_orientation else None
    )


def initial_joint_positions(arm: ArmModel, config: ScenarioConfig) -> np.ndarray:
    """q(0): the given joint positions, or the null-space optimum of the objective at the start."""
    if config.initial_joint_positions is not None:
        q0 = np.array(config.initial_joint_positions, dtype=float)
        if q0.shape != (arm.n,):
            raise ValueError(f"initial joint positions must have {arm.n} values, got {q0.shape}")
        return q0
    path = config.path
    if (isinstance(path, CirclePath) and config.initial_seed is None
            and config.objective == "manipulability"):
        return initial_configuration(arm, x0=path.start, kappa=config.gains.kappa)  # the paper's
    start = task_reference(arm, path, 0.0)
    return initial_configuration(
        arm, x0=start.x, seed=DEFAULT_SEED if config.initial_seed is None else config.initial_seed,
        kappa=config.gains.kappa, step=config.initial_step, rotation=start.rotation,
        objective=config.objective,
    )


def run_scenario(arm: ArmModel, config: ScenarioConfig | None = None,
                 predictor=None) -> ScenarioResult:
    """Run the closed loop and return the recorded signals.

    ``predictor``: what latency compensation predicts the state with, an object with
    ``predict(q, dq, tau, f, h)`` -> (q, dq) at t + h under the torque tau acting meanwhile
    (:class:`ddarm_idic.runtime.latency.StatePredictor` of ``arm``, the node's); needed only
    when ``config.horizon`` > 0.  With a delay or a prediction the recorded x, x_d, e, x' and
    m(q) are those of the measured state at its own time t (the controller's x_N', x_Nd'
    those of the state it predicted)."""
    config = config or ScenarioConfig()
    config.check_driver()
    horizon = config.horizon
    if horizon > 0.0 and predictor is None:
        raise ValueError("latency compensation with a command delay needs a state predictor")
    q0 = initial_joint_positions(arm, config)
    plant = arm
    if config.link_mass_scale != 1.0 or config.payload_mass != 0.0:
        plant = with_inertia_changes(arm, config.link_mass_scale, config.payload_mass)
    sim = ArmSimulator(plant, config.wall, q0, dt=config.dt, integrator=config.integrator,
                       payload=config.plant_payload)
    if config.payload is not None:
        arm = with_payload(arm, config.payload)  # the controller's own copy of the model
    limits = config.torque_limits
    controller = IdicController(
        arm, config.gains, config.weighting, law=config.controller_law(),
        basis=config.basis, objective=config.objective,
        torque_limits=None if limits is None else np.asarray(limits, dtype=float),
        singular_threshold=config.singular_threshold, null_ramp_time=config.null_ramp_time,
        null_speed_limit=config.null_speed_limit, control_period=config.control_period,
    )
    if config.delay_steps > 0 or horizon > 0.0:
        return _run_with_driver(arm, config, q0, sim, controller, predictor)
    ticks = int(round(config.duration * config.control_rate))
    n, m, r = arm.n, arm.m, arm.r
    mp = len(arm.position_axes)
    rec = {
        "t": np.empty(ticks), "q": np.empty((ticks, n)), "dq": np.empty((ticks, n)),
        "x": np.empty((ticks, mp)), "dx": np.empty((ticks, m)), "x_d": np.empty((ticks, mp)),
        "dx_d": np.empty((ticks, m)), "dx_N": np.empty((ticks, r)), "dx_Nd": np.empty((ticks, r)),
        "manipulability": np.empty(ticks), "tau": np.empty((ticks, n)), "f": np.empty((ticks, m)),
        "e": np.empty((ticks, m)),
    }
    t_sim = np.empty(ticks * config.substeps)
    f_sim = np.empty((ticks * config.substeps, m))
    start = time.perf_counter()
    for k in range(ticks):
        t = k * config.control_period
        reference = task_reference(arm, config.path, t)
        out = controller.compute(sim.q, sim.dq, sim.force, reference)
        for key, value in (
            ("t", t), ("q", sim.q), ("dq", sim.dq), ("x", out.x), ("dx", out.dx),
            ("x_d", reference.x),
            ("dx_d", reference.dx), ("dx_N", out.dx_N), ("dx_Nd", out.dx_Nd),
            ("manipulability", out.manipulability), ("tau", out.tau), ("f", sim.force),
            ("e", out.e),
        ):
            rec[key][k] = value
        sim.set_torque(out.tau)
        base = k * config.substeps
        for i in range(config.substeps):
            sim.step()
            t_sim[base + i] = sim.t
            f_sim[base + i] = sim.force
    wall_time = time.perf_counter() - start
    return ScenarioResult(
        t_sim=t_sim, f_sim=f_sim, wall_time=wall_time, position_rows=mp, q0=q0, **rec
    )


def _records(arm, ticks, substeps):
    n, m, r, mp = arm.n, arm.m, arm.r, len(arm.position_axes)
    rec = {
        "t": np.empty(ticks), "q": np.empty((ticks, n)), "dq": np.empty((ticks, n)),
        "x": np.empty((ticks, mp)), "dx": np.empty((ticks, m)), "x_d": np.empty((ticks, mp)),
        "dx_d": np.empty((ticks, m)), "dx_N": np.empty((ticks, r)), "dx_Nd": np.empty((ticks, r)),
        "manipulability": np.empty(ticks), "tau": np.empty((ticks, n)), "f": np.empty((ticks, m)),
        "e": np.empty((ticks, m)),
    }
    return rec, np.empty(ticks * substeps), np.empty((ticks * substeps, m))


def _run_with_driver(arm, config, q0, sim, controller, predictor) -> ScenarioResult:
    """:func:`run_scenario`'s loop with a command delay and/or latency compensation: each
    command waits in a queue until its time (the first command acts from t = 0: before it the
    arm is held at rest where it starts, as by a controller that ran before t = 0; a gravity
    arm does not fall for the first delay); the controller sees the state predicted to t + h
    and the reference at t + h."""
    ticks = int(round(config.duration * config.control_rate))
    N, delay, horizon = config.substeps, config.delay_steps, config.horizon
    rec, t_sim, f_sim = _records(arm, ticks, N)
    pending = collections.deque()  # (first step it acts at, torque)
    previous = np.zeros(arm.n)  # the last command: what acts while the state is predicted
    start = time.perf_counter()
    for k in range(ticks):
        t = k * config.control_period
        now = task_reference(arm, config.path, t)
        q, dq, f = sim.q, sim.dq, sim.force
        if horizon > 0.0:
            q_c, dq_c = predictor.predict(q, dq, previous, f, horizon)
            reference = task_reference(arm, config.path, t + horizon)
        else:
            q_c, dq_c, reference = q, dq, now
        out = controller.compute(q_c, dq_c, f, reference)
        p, R = end_effector_pose(arm, q)
        J = jacobian(arm, q)
        for key, value in (
            ("t", t), ("q", q), ("dq", dq), ("x", p[arm.position_axes]), ("dx", J @ dq),
            ("x_d", now.x), ("dx_d", now.dx), ("dx_N", out.dx_N), ("dx_Nd", out.dx_Nd),
            ("manipulability", manipulability(J)), ("tau", out.tau), ("f", f),
            ("e", task_error(arm.task_axes, p, R, np.asarray(now.x, dtype=float),
                             np.eye(3) if now.rotation is None else now.rotation)),
        ):
            rec[key][k] = value
        if k == 0:
            sim.set_torque(out.tau)
        previous = out.tau
        pending.append((k * N + delay, out.tau))
        for i in range(N):
            step = k * N + i
            while pending and pending[0][0] <= step:
                sim.set_torque(pending.popleft()[1])
            sim.step()
            t_sim[step] = sim.t
            f_sim[step] = sim.force
    wall_time = time.perf_counter() - start
    return ScenarioResult(
        t_sim=t_sim, f_sim=f_sim, wall_time=wall_time, position_rows=len(arm.position_axes),
        q0=q0, **rec
    )



# ------------------------------------------------------------------ Panda analogue
PANDA_CIRCLE_CENTER = (0.45, 0.0, 0.45)  # m, base frame: in front of the robot
PANDA_CIRCLE_RADIUS = 0.15  # m
PANDA_TABLE_DEPTH = 0.12  # m below the centre: the reference goes 3 cm into the table
PANDA_HAND_DOWN = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))  # R_d: TCP z axis down
# translation: the paper's B_d = 60 N s/m, K_d = 900 N/m (eq. 30) on x, y, z.
# orientation (rx, ry, rz; base axes, the hand pointing down so rz is the hand's axis):
# K_o in N m/rad, B_o in N m s/rad.  The hand's inertia about its own axis is small
# (Lambda_rz ~ 0.007 kg m^2 at the start): a damping B with B dt / Lambda > 1 is unstable
# at 250 Hz, so rz gets 0.3 (B dt / Lambda = 0.18); rx, ry (Lambda ~ 0.17, 0.5) are damped
# near critically.
PANDA_ORIENTATION_STIFFNESS = (30.0, 30.0, 10.0)
PANDA_ORIENTATION_DAMPING = (6.0, 6.0, 0.3)


def panda_gains(task_rows) -> ImpedanceGains:
    """The paper's gains on the position rows, K_o, B_o on the orientation rows; the null
    gains of the paper (beta_N = 20, kappa = 100)."""
    rows = np.asarray(task_rows)
    stiffness = [900.0 if row < 3 else PANDA_ORIENTATION_STIFFNESS[row - 3] for row in rows]
    damping = [60.0 if row < 3 else PANDA_ORIENTATION_DAMPING[row - 3] for row in rows]
    return ImpedanceGains(alpha=0.8, Bd=np.diag(damping), Kd=np.diag(stiffness), beta_N=20.0,
                          kappa=100.0)


def panda_path() -> SpatialCircle:
    """The circle in the vertical plane x = 0.45 m: it starts at the top, turns
    counter-clockwise about +x (first towards -y), reaches the bottom (3 cm below the
    table surface) at t = 3 s; the hand points down all along."""
    return SpatialCircle(
        center=PANDA_CIRCLE_CENTER, normal=(1.0, 0.0, 0.0), radius=PANDA_CIRCLE_RADIUS,
        duration=6.0, start_angle=0.0, direction=1.0, zero_direction=(0.0, 0.0, 1.0),
        orientation=PANDA_HAND_DOWN,
    )


def panda_table(stiffness: float = 200_000.0) -> ContactPlane:
    """The table: the plane z = 0.33 m, pressed from above (normal -z, into the table)."""
    c = PANDA_CIRCLE_CENTER
    return ContactPlane(point=(c[0], c[1], c[2] - PANDA_TABLE_DEPTH), normal=(0.0, 0.0, -1.0),
                        stiffness=stiffness)


def panda_scenario(
    arm: ArmModel, objective: str = "manipulability", wall: bool = True
) -> ScenarioConfig:
    """The Panda analogue of the paper's scenario for ``arm`` (from
    ``robots.load_named_arm("panda", task)``): 250 Hz control, 25 kHz integration, 6 s
    circle, table contact; V orthonormal in the inertia (``basis="weighted"``); the initial
    configuration is the objective's null-space optimum at the start pose, searched from
    Franka's ready posture."""
    from .robots import PANDA_READY

    return ScenarioConfig(
        gains=panda_gains(arm.task_axes), path=panda_path(), wall=panda_table() if wall else None,
        basis="weighted", objective=objective, initial_seed=PANDA_READY, initial_step=0.5,
    )
