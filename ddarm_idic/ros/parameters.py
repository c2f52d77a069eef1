"""Parameter and time helpers shared by the ddarm_idic nodes.

* :func:`declare` declares one parameter with a :class:`ParameterDescriptor`
  (description, read-only flag, ranges) and returns its value (the YAML/command
  line override, else the default).  Empty array defaults get their declared type
  (an empty YAML list ``[]`` carries no type).
* :func:`declare_model_parameters` / :func:`load_model` declare the arm-model
  parameters every node shares (``arm``, ``urdf_path``, ``locked_joints``, ``ee_frame``,
  ``task``, ``task_axes``, ``gravity``, ``joints``; all read-only) and build the
  :class:`~ddarm_idic.core.model.ArmModel`, with a one-line :class:`StartupError`
  on a bad URDF, frame, axis or joint list.
* :class:`ParameterValidation` is the ``add_on_set_parameters_callback`` of a node:
  it starts from success (parameters it has no check for, such as
  ``use_sim_time``, pass), runs per-parameter checks and an optional cross-check on
  the merged values, rejects with a reason, and calls ``on_applied`` from the
  post-set callback, i.e. after the new values are stored.
* :func:`report_unknown_overrides` warns at start-up about parameter overrides
  (params file, ``-p``) that name no declared parameter: a misspelt name would
  otherwise be silently ignored.
* :func:`declare_use_sim_time` gives ``use_sim_time`` the node's own default and a
  descriptor: the nodes that consume time (controller, trajectory, recorder) follow
  the simulator's ``/clock`` unless told otherwise, so that they run the paper's loop
  with the simulator when started with no parameter file (``ros2 run``); an explicit
  ``use_sim_time`` (params file, ``-p``) still wins.
* :func:`stamp_to_ns`, :func:`set_stamp`, :func:`ns_to_stamp`,
  :func:`ns_to_duration`, :func:`duration_to_ns`: integer-nanosecond time, the
  unit of the lockstep protocol (t_k = k * dt exactly).

Checks are plain functions ``value -> None | str`` (``None``: valid, a string: the
reason); :func:`positive`, :func:`finite`, :func:`one_of`, :func:`length`, ... build
them.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable, Mapping, Optional, Sequence

import numpy as np
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.parameter import Parameter

from ddarm_idic.core.model import ArmModel, ModelError, load_arm_model
from ddarm_idic.core.robots import ARMS
from ddarm_idic.core.task import NAMED_TASKS, task_rows
from ddarm_idic.ros.rclpy_internal import parameter_override_names

Check = Callable[[object], Optional[str]]

NS_PER_S = 1_000_000_000

#: Parameter types of empty-list defaults (``[]`` alone says nothing about the element type).
_EMPTY_LIST_TYPE = Parameter.Type.DOUBLE_ARRAY


class StartupError(RuntimeError):
    """A parameter or model problem at start-up: the node prints the message and exits != 0."""


# --------------------------------------------------------------------------- declaring


def float_range(low: float, high: float, step: float = 0.0) -> FloatingPointRange:
    """Inclusive range [low, high] for a double parameter (rclpy enforces it on every set)."""
    return FloatingPointRange(from_value=float(low), to_value=float(high), step=float(step))


def int_range(low: int, high: int, step: int = 1) -> IntegerRange:
    """Inclusive range [low, high] for an integer parameter."""
    return IntegerRange(from_value=int(low), to_value=int(high), step=int(step))


def describe(
    description: str,
    *,
    read_only: bool = False,
    floating_point_range: FloatingPointRange | None = None,
    integer_range: IntegerRange | None = None,
    constraints: str = "",
) -> ParameterDescriptor:
    """A ParameterDescriptor with the fields the nodes use."""
    desc = ParameterDescriptor(
        description=description, read_only=read_only, additional_constraints=constraints
    )
    if floating_point_range is not None:
        desc.floating_point_range = [floating_point_range]
    if integer_range is not None:
        desc.integer_range = [integer_range]
    return desc


def declare(
    node,
    name: str,
    default,
    description: str,
    *,
    read_only: bool = False,
    floating_point_range: FloatingPointRange | None = None,
    integer_range: IntegerRange | None = None,
    constraints: str = "",
    empty_type: Parameter.Type = _EMPTY_LIST_TYPE,
):
    """Declare ``name`` once with a descriptor and return its effective value.

    ``default`` fixes the type (``0.0`` double, ``[0.0]`` double array, ...).  An
    empty list default is declared as ``empty_type`` (DOUBLE_ARRAY unless told).
    A type mismatch in an override (``duration:=6`` for a double) raises
    :class:`StartupError` naming the parameter and the expected type.
    """
    desc = describe(
        description,
        read_only=read_only,
        floating_point_range=floating_point_range,
        integer_range=integer_range,
        constraints=constraints,
    )
    empty = isinstance(default, (list, tuple)) and len(default) == 0
    try:
        if empty:
            _declare_empty(node, name, empty_type, desc)
        else:
            node.declare_parameter(name, _as_default(default), desc)
    except InvalidParameterTypeException as exc:
        expected = _type_name(default, empty_type)
        raise StartupError(
            f"parameter '{name}' must be {expected}: {_first_line(exc)}"
        ) from None
    except (InvalidParameterValueException, ParameterException) as exc:
        raise StartupError(f"parameter '{name}': {_first_line(exc)}") from None
    return node.get_parameter(name).value


def _declare_empty(node, name, empty_type, desc):
    """Declare a typed array parameter whose default is empty.

    rclpy cannot take ``[]`` as a typed default (it infers BYTE_ARRAY) and an empty
    YAML list leaves a typed parameter unset, so: declare it typed and writable,
    store ``[]`` when nothing overrode it, then apply the real (maybe read-only)
    descriptor through the public ``set_descriptor``.
    """
    writable = describe(
        desc.description,
        floating_point_range=desc.floating_point_range[0] if desc.floating_point_range else None,
        integer_range=desc.integer_range[0] if desc.integer_range else None,
        constraints=desc.additional_constraints,
    )
    node.declare_parameter(name, empty_type, writable)
    param = node.get_parameter_or(name, None)
    if param is None or param.type_ == Parameter.Type.NOT_SET:
        result = node.set_parameters([Parameter(name, empty_type, [])])[0]
        if not result.successful:
            raise StartupError(f"parameter '{name}': {result.reason}")
    desc.type = empty_type.value
    node.set_descriptor(name, desc)


def _as_default(default):
    if isinstance(default, tuple):
        return list(default)
    return default


def _type_name(default, empty_type) -> str:
    if isinstance(default, bool):
        return "a bool (true/false)"
    if isinstance(default, int):
        return "an integer"
    if isinstance(default, float):
        return "a double (write 6.0, not 6)"
    if isinstance(default, str):
        return "a string"
    if isinstance(default, (list, tuple)):
        if not default:
            return f"a {empty_type.name.lower().replace('_', ' ')}"
        first = default[0]
        if isinstance(first, bool):
            return "a list of bools"
        if isinstance(first, int):
            return "a list of integers"
        if isinstance(first, float):
            return "a list of doubles (write [1.0, 2.0], not [1, 2])"
        return "a list of strings (quote y, n, on, off: YAML reads them as bools)"
    return type(default).__name__


def _first_line(exc) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


# --------------------------------------------------------------------------- model

MODEL_PARAMETER_NAMES = ("arm", "urdf_path", "locked_joints", "ee_frame", "task", "task_axes",
                         "gravity", "joints")
#: ``task`` values: the planar axes of ``task_axes`` (as before), or a named task of the core.
TASKS = ("axes",) + tuple(NAMED_TASKS)


def declare_model_parameters(node) -> dict:
    """Declare the shared, read-only arm-model parameters; return {name: value}."""
    values = {
        "arm": declare(
            node, "arm", "",
            f"a named arm of the package ({' | '.join(sorted(ARMS))}): its URDF (panda: from the "
            "installed example-robot-data) and its locked joints; empty: urdf_path",
            read_only=True, constraints="'' | " + " | ".join(sorted(ARMS)),
        ),
        "urdf_path": declare(
            node, "urdf_path", "",
            "URDF of the arm; empty: the package's config/ddarm2.urdf (or the URDF of arm)",
            read_only=True,
        ),
        "locked_joints": declare(
            node, "locked_joints", [],
            "URDF joints removed from the model and held at 0 (or mid-range), e.g. a gripper's "
            "fingers; empty: none (with arm: that arm's, e.g. the Panda's two finger joints)",
            read_only=True, empty_type=Parameter.Type.STRING_ARRAY,
        ),
        "task": declare(
            node, "task", "axes",
            "the task: axes (the base-frame axes of task_axes, the planar arm's x, y) | position "
            "(x, y, z: m = 3) | pose (x, y, z and the orientation, log map of SO(3): m = 6)",
            read_only=True, constraints=" | ".join(TASKS),
        ),
        "ee_frame": declare(
            node, "ee_frame", "ee_link",
            "frame whose origin is the end-effector point x = k(q) (eq. 1)", read_only=True,
        ),
        "task_axes": declare(
            node, "task_axes", ["x", "y"],
            "with task: axes, the rows of the end-effector twist (x, y, z, rx, ry, rz) that form "
            "the m task coordinates; quote them in YAML",
            read_only=True,
        ),
        "gravity": declare(
            node, "gravity", [0.0, 0.0, -9.81],
            "gravity vector in the base frame (m/s^2), three doubles", read_only=True,
        ),
        "joints": declare(
            node, "joints", ["joint1", "joint2", "joint3"],
            "joint names in the order of /effort_controller/commands data (all URDF joints)",
            read_only=True,
        ),
    }
    return values


def model_choice(node, urdf_from_topic: bool = False):
    """(urdf path or None, locked joints, task axes) of the declared model parameters;
    StartupError for a contradiction: ``arm`` with ``urdf_path`` (or with a URDF from the
    topic), an unknown ``arm`` or ``task``, or a ``task_axes`` override that is not the
    ``task``'s rows."""
    get = lambda name: node.get_parameter(name).value  # noqa: E731
    arm_name, urdf, task = get("arm"), get("urdf_path"), get("task")
    locked = list(get("locked_joints"))
    if arm_name and arm_name not in ARMS:
        raise StartupError(f"invalid parameter arm: must be one of {[''] + sorted(ARMS)}, got {arm_name!r}")
    if arm_name and (urdf or urdf_from_topic):
        source = "urdf_path" if urdf else "model_source robot_description"
        raise StartupError(f"arm '{arm_name}' and {source} both give the URDF: set only one")
    if task not in TASKS:
        raise StartupError(f"invalid parameter task: must be one of {list(TASKS)}, got {task!r}")
    axes = list(get("task_axes"))
    if task != "axes":
        overridden = "task_axes" in parameter_override_names(node)
        try:
            same = overridden and list(task_rows(axes)) == list(task_rows(task))
        except ValueError:
            same = False
        if overridden and not same:
            raise StartupError(
                f"task '{task}' (axes {list(NAMED_TASKS[task])}) contradicts task_axes {axes}: "
                "leave task_axes out, or use task: axes")
        axes = list(NAMED_TASKS[task])
    if arm_name:
        spec = ARMS[arm_name]
        try:
            urdf = str(spec.urdf_path())
        except ModelError as exc:
            raise StartupError(f"arm '{arm_name}': {_first_line(exc)}") from None
        if not locked:
            locked = list(spec.locked_joints)
    return (urdf or None), locked, axes


def load_model(node, urdf_path=None) -> ArmModel:
    """Build the ArmModel from the declared model parameters (StartupError on any problem);
    ``urdf_path``: a URDF file that replaces the parameters' (robot_description)."""
    get = lambda name: node.get_parameter(name).value  # noqa: E731
    urdf, locked, axes = model_choice(node, urdf_from_topic=urdf_path is not None)
    try:
        arm = load_arm_model(
            urdf_path or urdf,
            ee_frame=get("ee_frame"),
            task_axes=axes,
            gravity=list(get("gravity")),
            locked_joints=locked or None,
        )
        joint_order(arm, get("joints"))
    except ModelError as exc:
        raise StartupError(_first_line(exc)) from None
    return arm


def joint_order(arm: ArmModel, joints: Sequence[str]) -> np.ndarray:
    """Model velocity index of every name in ``joints`` (ModelError unless a permutation).

    ``command[i]`` belongs to joint ``joints[i]``, so ``tau[order] = command``.
    """
    joints = list(joints)
    model_names = list(arm.joint_names)
    if len(joints) != len(set(joints)):
        raise ModelError(f"joints {joints} contain duplicates")
    unknown = [name for name in joints if name not in model_names]
    if unknown:
        raise ModelError(f"joints {unknown} are not in the URDF (joints: {model_names})")
    missing = [name for name in model_names if name not in joints]
    if missing:
        raise ModelError(f"joints must list every URDF joint; missing {missing}")
    model = arm.model
    return np.array([model.joints[model.getJointId(name)].idx_v for name in joints], dtype=int)


# --------------------------------------------------------------------------- overrides


def unknown_overrides(node) -> list:
    """Names in the node's parameter overrides (params file, command line) it did not declare."""
    return sorted(name for name in parameter_override_names(node) if not node.has_parameter(name))


def report_unknown_overrides(node) -> list:
    """Warn once about overrides naming no parameter (call after declaring all); return them."""
    unknown = unknown_overrides(node)
    if unknown:
        node.get_logger().warning(
            f"unknown parameter(s) {unknown} in the parameter overrides are ignored (misspelt?)"
        )
    return unknown


# --------------------------------------------------------------------------- validation


class ParameterValidation:
    """On-set and post-set parameter callbacks of a node.

    ``checks`` maps a parameter name to a check ``value -> None | reason``.
    ``cross_check(values) -> None | reason`` sees every current value merged with the
    proposed ones (rclpy calls the on-set callback once per parameter even for a
    multi-parameter request).  ``on_applied(params)`` runs after rclpy stored the
    accepted values (post-set callback): apply them there.
    """

    def __init__(
        self,
        node,
        checks: Mapping[str, Check],
        cross_check: Callable[[dict], Optional[str]] | None = None,
        on_applied: Callable[[list], None] | None = None,
    ):
        self.node = node
        self.checks = dict(checks)
        self.cross_check = cross_check
        self.on_applied = on_applied
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)

    def reason(self, params: Iterable[Parameter]) -> Optional[str]:
        """Why this set of parameters is rejected, or None when it is valid."""
        params = list(params)
        for param in params:
            check = self.checks.get(param.name)
            if check is None:
                continue
            why = check(param.value)
            if why:
                return f"{param.name}: {why}"
        if self.cross_check is not None:
            values = self.current_values()
            values.update({p.name: p.value for p in params})
            why = self.cross_check(values)
            if why:
                return why
        return None

    def current_values(self) -> dict:
        values = {}
        for name, param in self.node.get_parameters_by_prefix("").items():  # every declared one
            if param.type_ != Parameter.Type.NOT_SET:
                values[name] = param.value
        return values

    def validate_current(self):
        """Run the checks on the values the node started with (StartupError if invalid)."""
        params = [self.node.get_parameter(name) for name in self.checks if self.node.has_parameter(name)]
        why = self.reason(params)
        if why:
            raise StartupError(f"invalid parameter {why}")

    def _on_set(self, params) -> SetParametersResult:
        result = SetParametersResult(successful=True)  # unknown parameters (use_sim_time) pass
        why = self.reason(params)
        if why:
            result.successful = False
            result.reason = why
        return result

    def _post_set(self, params):
        if self.on_applied is not None:
            self.on_applied(list(params))

    def detach(self):
        """Remove both callbacks from the node (a managed node's cleanup)."""
        self.node.remove_on_set_parameters_callback(self._on_set)
        self.node.remove_post_set_parameters_callback(self._post_set)


# checks ---------------------------------------------------------------------


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def finite(value) -> Optional[str]:
    if not _is_number(value) or not math.isfinite(value):
        return f"must be a finite number, got {value!r}"
    return None


def positive(value) -> Optional[str]:
    why = finite(value)
    if why:
        return why
    return None if value > 0 else f"must be > 0, got {value!r}"


def non_negative(value) -> Optional[str]:
    why = finite(value)
    if why:
        return why
    return None if value >= 0 else f"must be >= 0, got {value!r}"


def in_range(low: float, high: float, low_open: bool = False, high_open: bool = False) -> Check:
    """low <= value <= high (open ends with ``low_open`` / ``high_open``)."""

    def check(value):
        why = finite(value)
        if why:
            return why
        ok_low = value > low if low_open else value >= low
        ok_high = value < high if high_open else value <= high
        if ok_low and ok_high:
            return None
        return f"must be in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}, got {value!r}"

    return check


def one_of(choices: Iterable[str]) -> Check:
    choices = tuple(choices)

    def check(value):
        return None if value in choices else f"must be one of {list(choices)}, got {value!r}"

    return check


def length(count: int, element: Check | None = None) -> Check:
    """A list of exactly ``count`` elements, each passing ``element``."""

    def check(value):
        values = list(value)
        if len(values) != count:
            return f"must have {count} elements, got {len(values)}"
        return each(element)(values) if element else None

    return check


def each(element: Check) -> Check:
    """Every element of a list passes ``element``."""

    def check(value):
        for i, item in enumerate(list(value)):
            why = element(item)
            if why:
                return f"element {i}: {why}"
        return None

    return check


def all_of(*checks: Check) -> Check:
    def check(value):
        for c in checks:
            why = c(value)
            if why:
                return why
        return None

    return check


# --------------------------------------------------------------------------- time

USE_SIM_TIME = "use_sim_time"
_USE_SIM_TIME_HELP = {
    True: "true (this node's default): time from /clock, the simulator's sim time; "
          "false: wall time (a real arm, no /clock)",
    False: "false (this node's default): wall time; true: time from /clock",
}


def declare_use_sim_time(node, default: bool) -> bool:
    """Re-declare ``use_sim_time`` with ``default`` and a descriptor; return its value.

    rclpy declares ``use_sim_time`` (default false) before the node's own code runs.  It
    is undeclared and declared again through the public API: an override from a params
    file or ``-p use_sim_time:=...`` still wins over ``default`` (declare_parameter takes
    the override), and the declaration runs the time source's callback, which switches
    the clock to /clock.  Call it first in the node's constructor, before the node's own
    parameter callbacks exist.
    """
    node.undeclare_parameter(USE_SIM_TIME)
    return declare(node, USE_SIM_TIME, bool(default), _USE_SIM_TIME_HELP[bool(default)])



def stamp_to_ns(stamp) -> int:
    """builtin_interfaces/Time (or Duration) as integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def set_stamp(stamp, ns: int):
    """Write integer nanoseconds into an existing builtin_interfaces/Time (in place)."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    stamp.sec = sec
    stamp.nanosec = nanosec
    return stamp


def ns_to_stamp(ns: int):
    """A new builtin_interfaces/Time for integer nanoseconds."""
    from builtin_interfaces.msg import Time

    return set_stamp(Time(), ns)


def duration_to_ns(duration) -> int:
    """builtin_interfaces/Duration as integer nanoseconds."""
    return duration.sec * NS_PER_S + duration.nanosec


def ns_to_duration(ns: int):
    """A new builtin_interfaces/Duration for integer nanoseconds (>= 0)."""
    from builtin_interfaces.msg import Duration

    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Duration(sec=sec, nanosec=nanosec)


def seconds_to_ns(seconds: float) -> int:
    """Seconds (float) to integer nanoseconds, rounded to the nearest ns."""
    return int(round(float(seconds) * NS_PER_S))
