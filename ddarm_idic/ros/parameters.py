"""Declaring a node's parameters from their Specs (``ddarm_idic/contract/``), validating sets.

* :func:`declare_spec` declares one :class:`~ddarm_idic.contract.parameters.Spec` with a
  ParameterDescriptor (description, read-only, range, constraints) and returns its value (the
  YAML/command-line override, else the default); a wrong type is a one-line StartupError.
* :class:`ParameterValidation` is a node's ``add_on_set_parameters_callback``: it starts from
  success (``use_sim_time`` passes), rejects with the spec's reason, and applies after the set.
* :func:`declare_model_parameters` / :func:`load_model`: the shared arm-model parameters.
* :func:`declare_use_sim_time`: ``use_sim_time`` with the node's own default.
* integer-nanosecond time helpers (the unit of the lockstep protocol, t_k = k * dt exactly).

Tables and defaults: docs/nodes.md.
"""

from __future__ import annotations

from typing import Callable, Iterable, Mapping, Optional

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

from ddarm_idic.contract import model as M
from ddarm_idic.contract.model import MODEL_PARAMETER_NAMES, MODEL_PARAMETERS
from ddarm_idic.contract.model import joint_order  # noqa: F401 (the nodes' P.joint_order)
from ddarm_idic.contract.parameters import USE_SIM_TIME, Check, Spec, StartupError, use_sim_time
from ddarm_idic.core.model import ArmModel
from ddarm_idic.ros.rclpy_internal import parameter_override_names


NS_PER_S = 1_000_000_000

_TYPES = {
    "bool": Parameter.Type.BOOL, "integer": Parameter.Type.INTEGER,
    "double": Parameter.Type.DOUBLE, "string": Parameter.Type.STRING,
    "bool_array": Parameter.Type.BOOL_ARRAY, "integer_array": Parameter.Type.INTEGER_ARRAY,
    "double_array": Parameter.Type.DOUBLE_ARRAY, "string_array": Parameter.Type.STRING_ARRAY,
}
_TYPE_NAMES = {
    "bool": "a bool (true/false)",
    "integer": "an integer",
    "double": "a double (write 6.0, not 6)",
    "string": "a string",
    "bool_array": "a list of bools",
    "integer_array": "a list of integers",
    "double_array": "a list of doubles (write [1.0, 2.0], not [1, 2])",
    "string_array": "a list of strings (quote y, n, on, off: YAML reads them as bools)",
}


# --------------------------------------------------------------------------- declaring


def descriptor(spec: Spec, read_only: Optional[bool] = None) -> ParameterDescriptor:
    """The ParameterDescriptor of ``spec`` (``read_only`` overrides the spec's)."""
    desc = ParameterDescriptor(
        description=spec.description,
        read_only=spec.read_only if read_only is None else read_only,
        additional_constraints=spec.constraints,
    )
    if spec.range is not None and spec.type == "double":
        low, high = spec.range
        desc.floating_point_range = [
            FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    elif spec.range is not None:
        low, high = spec.range
        desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    return desc


def declare_spec(node, spec: Spec):
    """Declare ``spec`` once with its descriptor and return its effective value.

    An empty-list default is declared with the spec's type (an empty YAML list ``[]`` carries
    none). A type mismatch in an override (``duration:=6`` for a double) raises
    :class:`StartupError` naming the parameter and the expected type.
    """
    default = spec.default
    try:
        if isinstance(default, (list, tuple)) and len(default) == 0:
            _declare_empty(node, spec)
        else:
            node.declare_parameter(spec.name, list(default) if isinstance(default, tuple)
                                   else default, descriptor(spec))
    except InvalidParameterTypeException as exc:
        raise StartupError(
            f"parameter '{spec.name}' must be {_type_name(spec)}: {first_line(exc)}"
        ) from None
    except (InvalidParameterValueException, ParameterException) as exc:
        raise StartupError(f"parameter '{spec.name}': {first_line(exc)}") from None
    return node.get_parameter(spec.name).value


def declare_specs(node, specs: Iterable[Spec]) -> dict:
    """Declare every spec in order; {name: value}."""
    return {spec.name: declare_spec(node, spec) for spec in specs}


def _declare_empty(node, spec: Spec):
    """Declare a typed array parameter whose default is empty.

    rclpy cannot take ``[]`` as a typed default (it infers BYTE_ARRAY) and an empty
    YAML list leaves a typed parameter unset, so: declare it typed and writable,
    store ``[]`` when nothing overrode it, then apply the real (maybe read-only)
    descriptor through the public ``set_descriptor``.
    """
    ptype = _TYPES[spec.type]
    node.declare_parameter(spec.name, ptype, descriptor(spec, read_only=False))
    param = node.get_parameter_or(spec.name, None)
    if param is None or param.type_ == Parameter.Type.NOT_SET:
        result = node.set_parameters([Parameter(spec.name, ptype, [])])[0]
        if not result.successful:
            raise StartupError(f"parameter '{spec.name}': {result.reason}")
    desc = descriptor(spec)
    desc.type = ptype.value
    node.set_descriptor(spec.name, desc)


def _type_name(spec: Spec) -> str:
    if isinstance(spec.default, (list, tuple)) and not spec.default:
        return f"a {spec.type.replace('_', ' ')}"
    return _TYPE_NAMES[spec.type]


def first_line(exc) -> str:
    """The first line of an exception's message (the nodes' one-line errors)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


# --------------------------------------------------------------------------- model


def declare_model_parameters(node) -> dict:
    """Declare the shared, read-only arm-model parameters; return {name: value}."""
    return declare_specs(node, MODEL_PARAMETERS)


def _model_values(node) -> dict:
    return {name: node.get_parameter(name).value for name in MODEL_PARAMETER_NAMES}


def model_choice(node, urdf_from_topic: bool = False):
    """(urdf path or None, locked joints, task axes) of the declared model parameters
    (:func:`ddarm_idic.contract.model.model_choice`)."""
    return M.model_choice(_model_values(node), parameter_override_names(node), urdf_from_topic)


def load_model(node, urdf_path=None) -> ArmModel:
    """Build the ArmModel from the declared model parameters (StartupError on any problem);
    ``urdf_path``: a URDF file that replaces the parameters' (robot_description)."""
    return M.load_model(_model_values(node), parameter_override_names(node), urdf_path)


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

    ``checks`` maps a parameter name to a check ``value -> None | reason`` (or use
    :meth:`for_specs`). ``cross_check(values) -> None | reason`` sees every current value
    merged with the proposed ones (rclpy calls the on-set callback once per parameter even
    for a multi-parameter request).  ``on_applied(params)`` runs after rclpy stored the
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

    @classmethod
    def for_specs(cls, node, specs: Iterable[Spec], cross_check=None, on_applied=None):
        """The validation of ``specs``' checks."""
        checks = {spec.name: spec.check for spec in specs if spec.check is not None}
        return cls(node, checks, cross_check, on_applied)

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
        params = [self.node.get_parameter(name) for name in self.checks
                  if self.node.has_parameter(name)]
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


# --------------------------------------------------------------------------- time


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
    return declare_spec(node, use_sim_time(default))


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
