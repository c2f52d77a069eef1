"""One point of a parameter sweep: the ROS-free scenario of a parameter file with some
parameters changed, its metrics and its stability verdict (``sweep``, docs/tuning.md).

:func:`load_base` reads a parameter file (``config/ddarm_idic.yaml``, ``config/panda.yaml``,
any file of the nodes' parameters; what it leaves out is the package file's) into a
:class:`Base`: plain data, the same for every point.  :func:`run_point` runs one point (a
dict of :data:`PARAMETERS` values over the base) and returns its row: every parameter's
value, the comparison's metrics (:mod:`.comparison`), the paper's figures, the stability
metrics and the verdict (:mod:`.stability`).  A row is a pure function of (base, point):
nothing in it depends on the process, the host's clock or the order of the runs, except
``run_wall_s``.  :func:`grid_values`, :func:`random_spec` and :func:`sweep_points` turn the
command line's ``NAME=SPEC`` into points; bad input raises :class:`SweepError` with the
reason.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.decomposition import BASES
from ddarm_idic.core.initial import DEFAULT_SEED, InitialConfigurationError
from ddarm_idic.core.laws import LAWS, ImpedanceGains
from ddarm_idic.core.model import ModelError, default_config_path, load_arm_model
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.robots import ARMS
from ddarm_idic.core.scenario import ScenarioConfig, initial_joint_positions, run_scenario
from ddarm_idic.core.simulation import INTEGRATORS
from ddarm_idic.core.task import NAMED_TASKS
from ddarm_idic.core.trajectory import CirclePath, SpatialCircle
from ddarm_idic.runtime.gain_staging import gain_matrix
from ddarm_idic.runtime.latency import StatePredictor
from ddarm_idic.runtime.law_choice import law_in_effect

from . import comparison, stability

#: points a sweep may have (a typo in a grid is not a week of runs)
MAX_POINTS = 100_000


class SweepError(ValueError):
    """A parameter file, a grid or a point that cannot be run; the message says why."""


# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Parameter:
    name: str
    kind: str  # float | bool | choice
    unit: str
    description: str
    low: float | None = None  # the valid range of a float: low < v (low_open) or low <= v
    high: float | None = None
    low_open: bool = False
    choices: tuple = ()

    def check(self, value):
        """The value as the run takes it (float, bool or str); SweepError if it is not valid."""
        if self.kind == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            text = str(value).strip().lower()
            if text in ("true", "1", "yes", "on"):
                return True
            if text in ("false", "0", "no", "off"):
                return False
            raise SweepError(f"{self.name}: {value!r} is not a boolean (true | false)")
        if self.kind == "choice":
            if value not in self.choices:
                raise SweepError(f"{self.name}: {value!r} is not one of {', '.join(self.choices)}")
            return str(value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise SweepError(f"{self.name}: {value!r} is not a number") from None
        if isinstance(value, (bool, np.bool_)) or not math.isfinite(number):
            raise SweepError(f"{self.name}: {value!r} is not a finite number")
        below = number <= self.low if self.low_open else number < self.low
        if (self.low is not None and below) or (self.high is not None and number > self.high):
            interval = (f"{'(' if self.low_open else '['}{self.low:g}, "
                        f"{'inf)' if self.high is None else f'{self.high:g}]'}")
            raise SweepError(f"{self.name}: {number!r} is outside {interval}")
        return number


def _float(name, unit, description, low=None, high=None, low_open=False):
    return Parameter(name, "float", unit, description, low, high, low_open)


#: what a sweep may vary; everything else is the parameter file's
PARAMETERS = {p.name: p for p in (
    _float("Kd", "N/m", "task stiffness K_d on the position rows (K_d = Kd I there; orientation "
           "rows as in the file)", 0.0, 1e9, True),
    _float("Bd", "N s/m", "task damping B_d on the position rows (as Kd)", 0.0, 1e9, True),
    _float("alpha", "", "force feedback ratio alpha (eq. 28; 1: no force feedback term)",
           0.0, 1.0, True),
    _float("beta_N", "1/s", "null-space velocity gain beta_N (eq. 29)", 0.0, 1e9, True),
    _float("kappa", "", "gain of the objective's gradient in the null reference", 0.0, 1e9),
    Parameter("controller_law", "choice", "", "the control law (docs/why_idic.md)",
              choices=tuple(LAWS)),
    _float("wall_stiffness", "N/m", "contact stiffness K_e of the wall or plane", 0.0, 1e12),
    _float("integration_rate", "Hz", "simulator steps per second (a whole number of steps per "
           "control period)", 0.0, 1e7, True),
    _float("control_rate", "Hz", "controller ticks per second", 0.0, 1e5, True),
    _float("command_delay", "s", "from a state to when the command computed from it acts "
           "(rounded to integration steps)", 0.0, 1.0),
    Parameter("latency_compensation", "bool", "", "predict the state to t + min(command_delay, "
              "period) and sample the reference there (the node's realtime mode on sim time)"),
    _float("link_mass_scale", "", "the plant's link inertias / the controller's model's",
           0.0, 100.0, True),
    _float("payload_mass", "kg", "a point mass at the end-effector origin the controller does "
           "not know", 0.0, 1000.0),
)}


def check_point(point: dict) -> dict:
    """``point`` with every value checked (:meth:`Parameter.check`); SweepError otherwise."""
    out = {}
    for name, value in point.items():
        if name not in PARAMETERS:
            raise SweepError(f"unknown parameter '{name}' (choose from {', '.join(PARAMETERS)})")
        out[name] = PARAMETERS[name].check(value)
    return out


# ----------------------------------------------------------------------------- the base


@dataclass(frozen=True)
class Base:
    """What every point of a sweep shares: the parameter file, read once (plain data)."""

    source: str
    model: dict  # urdf (path or None), ee_frame, task_axes, gravity, locked_joints
    values: dict  # every PARAMETERS name -> its value from the file
    Kd: list  # m x m, the file's
    Bd: list
    torque_limits: list
    objective: str
    null_basis: str
    integrator: str
    wall: dict | None  # {"position" | "point", "normal", ...}
    path: dict
    initial: dict  # joint_positions | seed, objective
    duration: float
    notes: list = field(default_factory=list)  # what of the file the ROS-free run leaves out

    def document(self) -> dict:
        return asdict(self)

    def digest(self) -> str:
        """A hash of the base (which runs a --resume may keep)."""
        text = json.dumps(self.document(), sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _sections(params_file) -> dict:
    """{node: parameters} of ``params_file`` over the package file's (key by key)."""
    def read(path):
        try:
            document = yaml.safe_load(Path(path).read_text())
        except OSError as exc:
            raise SweepError(f"cannot read the parameter file '{path}': {exc.strerror}") from None
        except yaml.YAMLError as exc:
            raise SweepError(f"the parameter file '{path}' is not YAML: {exc}") from None
        if not isinstance(document, dict):
            raise SweepError(f"the parameter file '{path}' has no node sections")
        return {node: (body or {}).get("ros__parameters", {}) if isinstance(body, dict) else {}
                for node, body in document.items()}

    defaults = read(default_config_path())
    given = read(params_file)
    if not any(node in given for node in ("simulator", "idic_controller", "trajectory")):
        raise SweepError(f"the parameter file '{params_file}' has none of the sections "
                         "simulator, idic_controller, trajectory")
    out = {}
    for node in ("simulator", "idic_controller", "trajectory"):
        out[node] = {**defaults.get(node, {}), **given.get(node, {})}
    return out


def _model(ctl: dict) -> dict:
    arm, urdf, task = ctl.get("arm", ""), ctl.get("urdf_path", ""), ctl.get("task", "axes")
    locked = list(ctl.get("locked_joints") or [])
    if arm and arm not in ARMS:
        raise SweepError(f"arm: must be one of {sorted(ARMS)}, got {arm!r}")
    if arm and urdf:
        raise SweepError(f"arm '{arm}' and urdf_path both give the URDF: set only one")
    axes = list(NAMED_TASKS[task]) if task in NAMED_TASKS else list(ctl.get("task_axes", []))
    if task not in NAMED_TASKS and task != "axes":
        raise SweepError(f"task: must be axes, position or pose, got {task!r}")
    if arm:
        try:
            urdf = str(ARMS[arm].urdf_path())
        except ModelError as exc:
            raise SweepError(f"arm '{arm}': {exc}") from None
        locked = locked or list(ARMS[arm].locked_joints)
    return {"arm": arm, "urdf": urdf or None, "ee_frame": ctl.get("ee_frame", "ee_link"),
            "task_axes": [str(a) for a in axes], "gravity": [float(g) for g in ctl["gravity"]],
            "locked_joints": locked}


def _wall(sim: dict) -> dict | None:
    if not sim.get("wall_enabled", True):
        return None
    if sim.get("wall_normal"):
        return {"point": [float(v) for v in sim["wall_point"]],
                "normal": [float(v) for v in sim["wall_normal"]]}
    return {"position": float(sim["wall_position"])}


def _path(traj: dict) -> dict:
    keys = ("center", "radius", "duration", "start_angle", "clockwise", "normal",
            "zero_direction", "orientation", "end_orientation")
    return {key: traj[key] for key in keys if key in traj}


def _gains_block(arm, matrix, value):
    """``matrix`` with its position block replaced by value * I (value None: as it is)."""
    out = np.array(matrix, dtype=float)
    if value is not None:
        mp = len(arm.position_axes)
        out[:mp, :mp] = value * np.eye(mp)
    return out


def _position_gain(matrix, mp):
    """The value v of a position block v I, else None (the block is not a multiple of I)."""
    block = np.asarray(matrix, dtype=float)[:mp, :mp]
    value = float(block[0, 0])
    return value if np.array_equal(block, value * np.eye(mp)) else None


def load_base(params_file, duration: float | None = None, fixed: dict | None = None) -> Base:
    """The :class:`Base` of ``params_file`` (``fixed``: PARAMETERS values replacing the file's;
    ``duration``: s of the run, default the path's).  SweepError with the reason otherwise.

    The run is the core's (:func:`ddarm_idic.core.scenario.run_scenario`): the arm starts at
    rest where the path starts, the controller's model is the simulator's (the controller
    section's model parameters; ``link_mass_scale`` and ``payload_mass`` change the plant
    only).  The driver: in lockstep mode (both package files) a command acts at its own tick
    (``command_delay`` 0, no latency compensation); in realtime or timer mode after the
    file's ``command_delay`` with its ``latency_compensation``."""
    s = _sections(params_file)
    sim, ctl, traj = s["simulator"], s["idic_controller"], s["trajectory"]
    notes = []
    model = _model(ctl)
    arm = _arm(model)
    m = arm.m
    law, why = law_in_effect(ctl.get("controller_law", "idic"), ctl.get("weighting", ""))
    if why:
        raise SweepError(why)
    gains = {}
    for name in ("Kd", "Bd"):
        matrix, why = gain_matrix(ctl[name], m)
        if why:
            raise SweepError(f"{name}: {why}")
        gains[name] = matrix
    for name, value, allowed in (("objective", ctl.get("objective"), OBJECTIVES),
                                 ("null_basis", ctl.get("null_basis"), BASES),
                                 ("integrator", sim.get("integrator"), INTEGRATORS)):
        if value not in allowed:
            raise SweepError(f"{name}: must be one of {list(allowed)}, got {value!r}")
    if not ctl.get("use_force_feedback", True):
        raise SweepError("use_force_feedback: false is not modelled by the ROS-free run")
    if ctl.get("torque_rate_limit", 0.0):
        raise SweepError("torque_rate_limit is not modelled by the ROS-free run: set it to 0")
    if ctl.get("impedance_frame", "base") != "base":
        raise SweepError("impedance_frame: end_effector is not modelled by the ROS-free run "
                         "(base-frame gains only)")
    if traj.get("path", "circle") != "circle":
        raise SweepError(f"trajectory path: {traj['path']!r} is not modelled by the ROS-free run "
                         "(the circle only)")
    limits = [float(v) for v in ctl.get("torque_limits") or arm.effort_limits]
    if len(limits) != arm.n or not all(math.isfinite(v) and v > 0.0 for v in limits):
        raise SweepError(f"torque_limits: {arm.n} positive values needed, got {limits}")
    realtime = ctl.get("mode", "lockstep") != "lockstep"
    mp = len(arm.position_axes)
    values = {
        "Kd": _position_gain(gains["Kd"], mp), "Bd": _position_gain(gains["Bd"], mp),
        "alpha": ctl["alpha"], "beta_N": ctl["beta_N"], "kappa": ctl["kappa"],
        "controller_law": law, "wall_stiffness": sim["wall_stiffness"],
        "integration_rate": sim["integration_rate"], "control_rate": ctl["control_rate"],
        "command_delay": ctl["command_delay"] if realtime else 0.0,
        "latency_compensation": bool(ctl["latency_compensation"]) if realtime else False,
        "link_mass_scale": 1.0, "payload_mass": 0.0,
    }
    if sim.get("control_rate", ctl["control_rate"]) != ctl["control_rate"]:
        notes.append(f"simulator control_rate {sim['control_rate']} ignored: the controller's "
                     f"{ctl['control_rate']} ticks the run")
    if not realtime:
        notes.append("lockstep: command_delay 0, no latency compensation (each command acts "
                     "at its own tick)")
    notes.append("the run starts at rest at the path's start (initial_ee_position and the "
                 "trajectory's start_delay are not used)")
    values = {name: (PARAMETERS[name].check(v) if v is not None else None)
              for name, v in values.items()}
    values.update(check_point(fixed or {}))
    initial = {"objective": sim.get("initial_objective", ctl.get("objective")),
               "joint_positions": [float(v) for v in sim.get("initial_joint_positions") or []],
               "seed": [float(v) for v in sim.get("initial_seed") or []]}
    if not initial["seed"] and model["arm"] and ARMS[model["arm"]].seed is not None:
        initial["seed"] = list(ARMS[model["arm"]].seed)
    path = _path(traj)
    run_for = float(path["duration"] if duration is None else duration)
    if not (math.isfinite(run_for) and run_for > 0.0):
        raise SweepError(f"duration must be a positive number of seconds, got {duration!r}")
    base = Base(
        source=str(params_file), model=model, values=values, Kd=gains["Kd"].tolist(),
        Bd=gains["Bd"].tolist(), torque_limits=limits, objective=ctl["objective"],
        null_basis=ctl["null_basis"], integrator=sim["integrator"], wall=_wall(sim), path=path,
        initial=initial, duration=run_for, notes=notes,
    )
    build(base, {})  # the file's own point must build (a bad path, wall or start says so now)
    return base


# ----------------------------------------------------------------------------- one run

_LOCAL = threading.local()  # per thread: a worker thread never shares a model's scratch data


def _arm(model: dict):
    cache = _LOCAL.__dict__.setdefault("arms", {})
    key = json.dumps(model, sort_keys=True)
    if key not in cache:
        try:
            cache[key] = load_arm_model(model["urdf"], ee_frame=model["ee_frame"],
                                        task_axes=model["task_axes"], gravity=model["gravity"],
                                        locked_joints=model["locked_joints"] or None)
        except ModelError as exc:
            raise SweepError(f"model: {exc}") from None
    return cache[key]


def _rotation(quaternion):
    x, y, z, w = (float(v) for v in quaternion)
    if not math.isclose(x * x + y * y + z * z + w * w, 1.0, abs_tol=1e-6):
        raise SweepError(f"orientation {list(quaternion)} is not a unit quaternion (x, y, z, w)")
    return np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix())


def _path_object(spec: dict, arm):
    center = tuple(float(c) for c in spec["center"])
    direction = -1.0 if spec.get("clockwise") else 1.0
    try:
        if len(center) == 2:
            if arm.has_orientation:
                raise SweepError("a planar circle (center of 2 values) for a task with "
                                 "orientation rows: give center 3 values")
            return CirclePath(center=center, radius=float(spec["radius"]),
                              duration=float(spec["duration"]),
                              start_angle=float(spec["start_angle"]), direction=direction)
        end = spec.get("end_orientation") or None
        return SpatialCircle(
            center=center, normal=tuple(spec["normal"]), radius=float(spec["radius"]),
            duration=float(spec["duration"]), start_angle=float(spec["start_angle"]),
            direction=direction, zero_direction=tuple(spec["zero_direction"]),
            orientation=_rotation(spec["orientation"]),
            end_orientation=None if end is None else _rotation(end))
    except (ValueError, TypeError, KeyError) as exc:
        if isinstance(exc, SweepError):
            raise
        raise SweepError(f"trajectory: {exc}") from None


def _wall_object(spec, stiffness):
    if spec is None:
        return None
    try:
        if "point" in spec:
            return ContactPlane.through(spec["point"], spec["normal"], stiffness)
        return Wall(position=spec["position"], stiffness=stiffness)
    except (ValueError, ZeroDivisionError) as exc:
        raise SweepError(f"wall: {exc}") from None


def effective(base: Base, point: dict) -> dict:
    """Every PARAMETERS value of ``point`` over the base (checked)."""
    return {**base.values, **check_point(point)}


def build(base: Base, point: dict):
    """(arm, ScenarioConfig) of ``point``; SweepError if it cannot run."""
    v = effective(base, point)
    arm = _arm(base.model)
    substeps = v["integration_rate"] / v["control_rate"]
    if abs(substeps - round(substeps)) > 1e-9 * substeps or round(substeps) < 1:
        raise SweepError(f"integration_rate / control_rate = {v['integration_rate']:g} / "
                         f"{v['control_rate']:g} is not a whole number of steps per period")
    gains = ImpedanceGains(alpha=v["alpha"], Bd=_gains_block(arm, base.Bd, v["Bd"]),
                           Kd=_gains_block(arm, base.Kd, v["Kd"]), beta_N=v["beta_N"],
                           kappa=v["kappa"])
    for name in ("Kd", "Bd"):
        if gain_matrix(getattr(gains, name).ravel().tolist(), arm.m)[1]:
            raise SweepError(f"{name} = {v[name]!r}: the gain matrix is not positive definite")
    config = ScenarioConfig(
        control_rate=v["control_rate"], substeps=int(round(substeps)), duration=base.duration,
        gains=gains, law=v["controller_law"], path=_path_object(base.path, arm),
        wall=_wall_object(base.wall, v["wall_stiffness"]), integrator=base.integrator,
        basis=base.null_basis, objective=base.objective, command_delay=v["command_delay"],
        latency_compensation=v["latency_compensation"],
        torque_limits=None if list(base.torque_limits) == list(arm.effort_limits)
        else tuple(base.torque_limits),
        link_mass_scale=v["link_mass_scale"], payload_mass=v["payload_mass"],
    )
    try:
        config.check_driver()
    except ValueError as exc:
        raise SweepError(str(exc)) from None
    config.initial_joint_positions = _start(base, arm, config)
    return arm, config


def _start(base, arm, config) -> tuple:
    """q(0), the same for every point of the base (the objective's optimum at the path's
    start, searched with the file's kappa: the simulator's, which knows no controller gain)."""
    cache = _LOCAL.__dict__.setdefault("starts", {})
    key = json.dumps([base.model, base.path, base.initial, base.values["kappa"]], sort_keys=True)
    if key not in cache:
        given = base.initial["joint_positions"]
        seed = base.initial["seed"] or (None if arm.n == len(DEFAULT_SEED) else [])
        if not given and seed == []:
            raise SweepError(f"initial_seed: no default seed for a {arm.n}-joint arm: give "
                             "initial_seed or initial_joint_positions")
        start = replace(config, objective=base.initial["objective"],
                        gains=replace(config.gains, kappa=base.values["kappa"]),
                        initial_joint_positions=tuple(given) if given else None,
                        initial_seed=tuple(seed) if seed else None)
        try:
            cache[key] = tuple(float(v) for v in initial_joint_positions(arm, start))
        except (InitialConfigurationError, ValueError) as exc:
            raise SweepError(f"initial configuration: {exc}") from None
    return cache[key]


#: the comparison's metrics in a row, then the paper's figures
ROW_METRICS = tuple(comparison.METRICS) + (
    "first_contact_s", "last_contact_s", "null_velocity_error_pre_contact_max",
    "force_at_path_midpoint_N",
)
#: the columns of runs.csv after the parameters (run_wall_s: the only one that is not a pure
#: function of the point)
COLUMNS = ("run", "key") + tuple(PARAMETERS) + ROW_METRICS + tuple(stability.STABILITY_METRICS) \
    + ("run_wall_s",)
#: run_point's failures that are the run's, not the input's (a state the numbers cannot follow)
NUMERICAL_FAILURES = (np.linalg.LinAlgError, ArithmeticError, ValueError)


def point_key(point: dict) -> str:
    """The point's identity in runs.csv: its checked values, sorted by name."""
    checked = check_point(point)
    return json.dumps({k: checked[k] for k in sorted(checked)}, separators=(",", ":"))


def run_point(base: Base, point: dict) -> dict:
    """The row of ``point`` (module docstring); raises SweepError for bad input only (a run
    that fails numerically is a row with the verdict ``unstable``)."""
    started = time.perf_counter()
    arm, config = build(base, point)
    row = {"key": point_key(point), **effective(base, point)}
    row.update({key: None for key in ROW_METRICS})
    try:
        with np.errstate(all="ignore"):
            result = run_scenario(arm, config, predictor=StatePredictor(arm))
    except NUMERICAL_FAILURES as exc:
        row.update({key: None for key in stability.STABILITY_METRICS})
        row.update(verdict="unstable", verdict_reasons=f"run failed: {type(exc).__name__}: {exc}",
                   non_finite=True)
        row["run_wall_s"] = time.perf_counter() - started
        return row
    finite = bool(np.isfinite(result.q).all() and np.isfinite(result.dq).all())
    force = np.linalg.norm(result.f_sim, axis=1)
    row.update(stability.assess(result.t, result.tau, controller_limits(arm, config),
                                result.t_sim, force, result.error, finite))
    if finite and np.isfinite(result.tau).all():
        try:
            with np.errstate(all="ignore"):
                run = comparison.comparison_run_from_scenario(arm, result, "", config.gains.kappa)
        except NUMERICAL_FAILURES:  # a singular state on the way: the metrics stay empty
            run = None
        metrics = comparison.comparison_metrics(run) if run is not None else {}
        row.update({key: metrics.get(key) for key in ROW_METRICS if key in metrics})
        middle = 0.5 * config.path.duration
        k = int(round(middle * config.control_rate))
        if k < len(result.t):
            row["force_at_path_midpoint_N"] = float(np.linalg.norm(result.f[k]))
    row["run_wall_s"] = time.perf_counter() - started
    return row


def controller_limits(arm, config) -> np.ndarray:
    return arm.effort_limits if config.torque_limits is None else np.asarray(config.torque_limits)


# ----------------------------------------------------------------------------- points


def _number(name, text):
    try:
        value = float(text)
    except ValueError:
        raise SweepError(f"{name}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise SweepError(f"{name}: {text!r} is not a finite number")
    return value


def _split(spec: str):
    name, sep, body = spec.partition("=")
    name, body = name.strip(), body.strip()
    if not sep or not name:
        raise SweepError(f"{spec!r}: expected NAME=VALUES")
    if name not in PARAMETERS:
        raise SweepError(f"unknown parameter '{name}' (choose from {', '.join(PARAMETERS)})")
    if not body:
        raise SweepError(f"{name}: no values (an empty range)")
    return name, PARAMETERS[name], body


def _listed(name, parameter, body):
    items = [item.strip() for item in body.split(",")]
    if any(not item for item in items):
        raise SweepError(f"{name}: an empty value in {body!r}")
    values = [parameter.check(item) for item in items]
    if len(set(values)) != len(values):
        raise SweepError(f"{name}: a value is repeated in {body!r}")
    return values


def grid_values(spec: str) -> tuple:
    """(name, values) of a ``--grid NAME=SPEC``: ``a:b:n`` (n values from a to b),
    ``a:b:n:log`` (log-spaced), or ``v1,v2,...``."""
    name, parameter, body = _split(spec)
    if ":" not in body:
        return name, _listed(name, parameter, body)
    if parameter.kind != "float":
        raise SweepError(f"{name}: a {parameter.kind} takes a list (v1,v2,...), not a range")
    parts = [part.strip() for part in body.split(":")]
    log = len(parts) == 4 and parts[3] == "log"
    if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
        raise SweepError(f"{name}: a range is a:b:n or a:b:n:log, got {body!r}")
    a, b = _number(name, parts[0]), _number(name, parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise SweepError(f"{name}: the count n in a:b:n must be an integer, got {parts[2]!r}")
    if count < 1:
        raise SweepError(f"{name}: {count} values (an empty range)")
    if count > 1 and a == b:
        raise SweepError(f"{name}: {count} values from {a:g} to itself")
    if log:
        if a <= 0.0 or b <= 0.0:
            raise SweepError(f"{name}: a log range needs positive ends, got {a:g}:{b:g}")
        values = np.geomspace(a, b, count)
    else:
        values = np.linspace(a, b, count)
    return name, [parameter.check(float(v)) for v in values]


def random_spec(spec: str) -> tuple:
    """(name, draw) of a ``--random NAME=SPEC``: ``a:b`` (uniform), ``a:b:log``
    (log-uniform) or ``v1,v2,...`` (one of them); draw(rng) gives a value."""
    name, parameter, body = _split(spec)
    if ":" not in body:
        values = _listed(name, parameter, body)
        return name, lambda rng: values[int(rng.integers(len(values)))]
    if parameter.kind != "float":
        raise SweepError(f"{name}: a {parameter.kind} takes a list (v1,v2,...), not a range")
    parts = [part.strip() for part in body.split(":")]
    log = len(parts) == 3 and parts[2] == "log"
    if len(parts) not in (2, 3) or (len(parts) == 3 and not log):
        raise SweepError(f"{name}: a random range is a:b or a:b:log, got {body!r}")
    a, b = _number(name, parts[0]), _number(name, parts[1])
    if not a < b:
        raise SweepError(f"{name}: an empty range {a:g}:{b:g} (a < b needed)")
    parameter.check(a), parameter.check(b)
    if log:
        if a <= 0.0:
            raise SweepError(f"{name}: a log range needs positive ends, got {a:g}:{b:g}")
        return name, lambda rng: parameter.check(float(math.exp(rng.uniform(math.log(a),
                                                                             math.log(b)))))
    return name, lambda rng: parameter.check(float(rng.uniform(a, b)))


def sweep_points(grid: list, random: list = (), samples: int = 0, seed: int = 0) -> list:
    """The points: the product of the grid's values (the first parameter slowest), each with
    ``samples`` draws of the random parameters (from ``seed``); SweepError for a parameter
    given twice, a random part without samples, or more than :data:`MAX_POINTS` points."""
    if not grid and not random:
        raise SweepError("no points: give --grid or --random")
    names = [name for name, _ in grid] + [name for name, _ in random]
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise SweepError(f"parameter(s) {', '.join(repeated)} given more than once")
    if random and samples < 1:
        raise SweepError("--random needs --samples N (N >= 1)")
    if samples and not random:
        raise SweepError("--samples needs a --random parameter")
    size = math.prod(len(values) for _, values in grid) * (samples if random else 1)
    if size > MAX_POINTS:
        raise SweepError(f"{size} points: more than {MAX_POINTS}")
    rng = np.random.default_rng(seed)
    points = []
    for combo in itertools.product(*(values for _, values in grid)):
        point = dict(zip((name for name, _ in grid), combo))
        if not random:
            points.append(point)
            continue
        for _ in range(samples):
            points.append({**point, **{name: draw(rng) for name, draw in random}})
    return points
