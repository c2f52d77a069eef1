"""A parameter as data (:class:`Spec`), the checks its values pass, and :class:`StartupError`.

A check is a function ``value -> None | reason`` (None: valid); the builders below make them.
``ddarm_idic/ros/parameters.py`` declares a Spec on a node; docs/nodes.md shows the tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

Check = Callable[[object], Optional[str]]

#: ROS parameter types (rcl_interfaces/ParameterType names, lower case).
TYPES = ("bool", "integer", "double", "string", "bool_array", "integer_array", "double_array",
         "string_array")


class StartupError(RuntimeError):
    """A parameter or model problem at start-up: the node prints the message and exits != 0."""


def type_of(default) -> str:
    """The ROS type a default declares (an empty list says nothing: give Spec.type)."""
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "integer"
    if isinstance(default, float):
        return "double"
    if isinstance(default, str):
        return "string"
    if isinstance(default, (list, tuple)) and default:
        return type_of(default[0]) + "_array"
    raise ValueError(f"no ROS type for the default {default!r}: give the Spec a type")


@dataclass(frozen=True)
class Spec:
    """One parameter of a node.

    ``range`` (low, high) is the descriptor's inclusive floating-point or integer range (rclpy
    refuses a value outside it before ``check`` runs); ``constraints`` is the descriptor's
    ``additional_constraints`` text; ``type`` defaults to the default's type.
    """

    name: str
    default: object
    description: str
    check: Optional[Check] = None
    read_only: bool = False
    range: Optional[tuple] = None
    constraints: str = ""
    type: str = ""

    def __post_init__(self):
        if not self.type:
            object.__setattr__(self, "type", type_of(self.default))
        if self.type not in TYPES:
            raise ValueError(f"{self.name}: unknown type {self.type!r}")
        if self.range is not None and self.type not in ("integer", "double"):
            raise ValueError(f"{self.name}: a range needs an integer or double parameter")


def by_name(specs: Iterable[Spec]) -> dict:
    return {spec.name: spec for spec in specs}


# --------------------------------------------------------------------------- checks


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


def not_empty(value) -> Optional[str]:
    return None if value else "must not be empty"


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
        return (f"must be in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}, "
                f"got {value!r}")

    return check


def integer_in(low: int, high: int) -> Check:
    def check(value):
        if isinstance(value, int) and not isinstance(value, bool) and low <= value <= high:
            return None
        return f"must be an integer in [{low}, {high}], got {value!r}"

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


def empty_or(check: Check) -> Check:
    """An empty list, or a value passing ``check``."""
    return lambda value: None if len(value) == 0 else check(value)


def unit_quaternion(value) -> Optional[str]:
    """Four finite numbers x, y, z, w of unit norm (within 1e-6)."""
    why = length(4, finite)(value)
    if why:
        return why
    norm = math.hypot(*(float(v) for v in value))  # no overflow for huge components
    if abs(norm - 1.0) <= 1e-6:
        return None
    return f"must be a unit quaternion (x, y, z, w), |q| = {norm:.6g}"


def direction(bound: float) -> Check:
    """Three finite numbers in [-bound, bound], not all zero (normalised where used)."""
    components = length(3, in_range(-bound, bound))

    def check(value):
        why = components(value)
        if why:
            return why
        if math.hypot(*(float(v) for v in value)) > 1e-9:
            return None
        return "must not be the zero vector"

    return check


def per_joint(joints, upper=None, what="limit", allow_zero=False,
              upper_name="the URDF effort limit") -> Check:
    """A list of one finite number per joint, > 0 (>= 0 with allow_zero), <= upper[i] if given."""
    sign = ">= 0" if allow_zero else "> 0"

    def check(value):
        values = list(value)
        if len(values) != len(joints):
            return (f"must have {len(joints)} values (one per joint, joints order), "
                    f"got {len(values)}")
        for i, (name, v) in enumerate(zip(joints, values)):
            ok = isinstance(v, float) and math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
            if not ok:
                return f"{what} of {name} must be a finite number {sign}, got {v!r}"
            if upper is not None and v > upper[i] * (1.0 + 1e-12):
                return f"{what} of {name} ({v}) exceeds {upper_name} ({upper[i]})"
        return None

    return check


def finite_list(count, bound=math.inf) -> Check:
    """``count`` finite doubles within +-bound."""

    def check(value):
        values = list(value)
        if len(values) != count:
            return f"must have {count} values, got {len(values)}"
        if not all(isinstance(v, float) and math.isfinite(v) for v in values):
            return f"must be finite numbers, got {values}"
        if any(abs(v) > bound for v in values):
            return f"must be within +-{bound:g}, got {values}"
        return None

    return check


# --------------------------------------------------------------------------- time

USE_SIM_TIME = "use_sim_time"
_USE_SIM_TIME_HELP = {
    True: "true (this node's default): time from /clock, the simulator's sim time; "
          "false: wall time (a real arm, no /clock)",
    False: "false (this node's default): wall time; true: time from /clock",
}


def use_sim_time(default: bool) -> Spec:
    """``use_sim_time`` with a node's own default (rclpy's is false)."""
    return Spec(USE_SIM_TIME, bool(default), _USE_SIM_TIME_HELP[bool(default)])
