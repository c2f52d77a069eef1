"""The controller's parameters: names, defaults, descriptions, ranges and checks, as plain data.

Decides which values each parameter may take.  :func:`controller_parameters` gives one
:class:`Spec` per parameter (after the shared model parameters); the node declares them
with a ParameterDescriptor each and rejects a value when its ``check`` returns a reason.
``config/ddarm_idic.yaml`` repeats every default (a test keeps them equal).
:func:`law_cross_check` is the one check across parameters: ``controller_law`` and the
deprecated ``weighting`` (:func:`law_in_effect`).

ROS-free: strings, numbers and check functions ``value -> None | reason``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

from ddarm_idic.core.controller import WEIGHTINGS
from ddarm_idic.core.decomposition import BASES
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.laws import DEFAULT_LAW, LAW_DESCRIPTIONS, LAW_WEIGHTING, LAWS

from .gain_staging import MAX_GAIN, finite_list_check, gain_check, per_joint_check
from .safe_command import SAFE_COMMANDS
from .stop_ramp import MAX_STOP_RAMP_TIME
from .wrench_intake import FT_SIGNS

MODES = ("lockstep", "realtime", "timer")
MODEL_SOURCES = ("urdf_path", "robot_description")
RELIABILITIES = ("auto", "reliable", "best_effort")
#: Values of the deprecated ``weighting``: empty (the metric of controller_law) or a metric.
WEIGHTING_VALUES = ("",) + WEIGHTINGS
#: Sanity bounds of hold_damping (N m s/rad) and ft_bias (N, N m).
MAX_DAMPING = 1e6
MAX_BIAS = 1e6


@dataclass(frozen=True)
class Spec:
    name: str
    default: object
    description: str
    check: Optional[Callable] = None
    read_only: bool = False
    float_range: Optional[tuple] = None  # (low, high): the descriptor's floating_point_range
    int_range: Optional[tuple] = None
    constraints: str = ""


#: Declared when the node is created, before any configure (the rest: at configure).
AUTOSTART = Spec(
    "autostart", True, "configure and activate when the node starts (what ros2 run always did); "
    "false: a managed start, the node waits unconfigured for ros2 lifecycle set configure, "
    "activate (docs/nodes.md Lifecycle)", read_only=True)


def one_of(choices):
    choices = tuple(choices)
    return lambda v: None if v in choices else f"must be one of {list(choices)}, got {v!r}"


def in_range(low, high, low_open=False):
    def check(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return f"must be a finite number, got {v!r}"
        if (v > low if low_open else v >= low) and v <= high:
            return None
        return f"must be in {'(' if low_open else '['}{low}, {high}], got {v!r}"

    return check


def integer_in(low, high):
    return lambda v: (None if isinstance(v, int) and not isinstance(v, bool) and low <= v <= high
                      else f"must be an integer in [{low}, {high}], got {v!r}")


def law_in_effect(controller_law: str, weighting: str):
    """(law, None): the law a tick runs for these two parameters; (None, reason) if they
    contradict each other.

    ``controller_law`` chooses the law (and with it the metric W, :data:`LAW_WEIGHTING`).
    ``weighting`` is the older, deprecated way: empty or the law's own metric changes
    nothing; ``identity`` with the default law (``idic``) is the older spelling of
    ``identity_weighting`` (what ``weighting: identity`` always meant); any other metric
    contradicts the law (``projected_osc`` and ``no_null_control`` have no W = I form,
    ``identity_weighting`` no W = H form).
    """
    if weighting in ("", LAW_WEIGHTING.get(controller_law)):
        return controller_law, None
    if controller_law == DEFAULT_LAW and weighting == "identity":
        return "identity_weighting", None
    metric = "W = H" if LAW_WEIGHTING.get(controller_law) == "inertia" else "W = I"
    return None, (
        f"weighting: '{weighting}' contradicts controller_law '{controller_law}' (a {metric} law); "
        "leave weighting empty (deprecated: controller_law chooses the law and its W)")


def law_cross_check(values: dict):
    """The cross-parameter check of controller_law and weighting (None: consistent)."""
    if "controller_law" not in values or "weighting" not in values:
        return None
    return law_in_effect(values["controller_law"], values["weighting"])[1]


def reachable_laws(controller_law: str) -> list:
    """The laws a node started with ``controller_law`` can run: the law itself and those the
    deprecated ``weighting`` may switch to at runtime (what the warm-up must cover)."""
    laws = [controller_law]
    for weighting in WEIGHTINGS:
        law, _ = law_in_effect(controller_law, weighting)
        if law is not None and law not in laws:
            laws.append(law)
    return laws


def controller_parameters(arm, joints, urdf_limits, base_frame_check) -> list:
    """Every parameter of idic_controller after the model parameters (joints order limits)."""
    m, n = arm.m, arm.n
    gains = f"{m * m} values (row-major) or {m} (diagonal); symmetric positive definite"
    S = Spec
    return [
        AUTOSTART,
        S("base_frame", "base_link", "frame of the task coordinates, the reference and the published "
          f"errors/forces; must be the model's root frame ({arm.base_frame})", base_frame_check, True),
        S("mode", "lockstep", "lockstep: one tick per simulator tick state, a pure function of sim "
          "time | realtime (real arms): a tick on the first state at or after each control period, "
          "latency compensated | timer: a control_rate timer on the node clock (slower drivers)",
          one_of(MODES), True, constraints=" | ".join(MODES)),
        S("wait_for_reference", False, "lockstep: no tick before a valid /idic/reference has "
          "arrived (the simulator waits at its tick state meanwhile), so the run has the path from "
          "its first tick whatever the order of discovery; bringup and the launch file set it in "
          "lockstep. Other modes: ignored", read_only=True),
        S("control_rate", 250.0, "control rate (Hz): the tick period of every mode",
          in_range(0.0, 10000.0, low_open=True), True, (0.0, 10000.0)),
        S("alpha", 0.8, "force feedback ratio alpha of eq. 20 / 28 (0 < alpha <= 1)",
          in_range(0.0, 1.0, low_open=True), float_range=(0.0, 1.0), constraints="0 < alpha <= 1"),
        S("Bd", [60.0, 0.0, 0.0, 60.0], "desired task damping B_d (N s/m, N m s/rad on orientation "
          "rows, eq. 30): m x m row-major, or m values for a diagonal", gain_check(m), constraints=gains),
        S("Kd", [900.0, 0.0, 0.0, 900.0], "desired task stiffness K_d (N/m, N m/rad on orientation "
          "rows, eq. 30): m x m row-major, or m values for a diagonal", gain_check(m), constraints=gains),
        S("beta_N", 20.0, "null-space velocity gain beta_N (1/s, B_N = beta_N Lambda_N, eq. 29)",
          in_range(0.0, MAX_GAIN, low_open=True), float_range=(0.0, MAX_GAIN), constraints="> 0"),
        S("kappa", 100.0, "gain kappa of the objective's gradient in the null velocity reference "
          "(section 5); 0: null motion only damped", in_range(0.0, MAX_GAIN),
          float_range=(0.0, MAX_GAIN), constraints=">= 0"),
        S("objective", "manipulability", "secondary objective whose gradient the null motion climbs "
          "(x_Nd' = kappa Lambda_N^-1 V^T grad p): manipulability (the paper's) | joint_centre "
          "(the joints toward mid-range) | joint_limits (away from the URDF limits)",
          one_of(OBJECTIVES), True, constraints=" | ".join(OBJECTIVES)),
        S("null_basis", "euclidean", "normalisation of the null basis V: euclidean (V^T V = I, the "
          "paper's) | weighted (V^T W V = I, better conditioned Lambda_N on 7-joint arms)",
          one_of(BASES), True, constraints=" | ".join(BASES)),
        S("controller_law", DEFAULT_LAW, "the control law (docs/why_idic.md): " + " | ".join(
            f"{name} ({LAW_DESCRIPTIONS[name]})" for name in LAWS), one_of(LAWS), True,
          constraints=" | ".join(LAWS)),
        S("weighting", "", "deprecated, use controller_law: empty (the metric W of controller_law) "
          "| inertia (W = H) | identity (W = I: with controller_law idic, the older spelling of "
          "identity_weighting; switches between the two at runtime); a metric that contradicts "
          "controller_law is rejected", one_of(WEIGHTING_VALUES),
          constraints="'' | " + " | ".join(WEIGHTINGS)),
        S("torque_limits", [200.0, 100.0, 40.0], "torque limit (N m) per joint in joints order; "
          "the command is clipped to +-limit", per_joint_check(joints, urdf_limits),
          constraints=f"{n} values, 0 < limit <= URDF effort limit {list(urdf_limits)}"),
        S("use_force_feedback", True, "use the measured wrench as f (eq. 28); false: f = 0 and no "
          "waiting for the wrench"),
        S("torque_rate_limit", 0.0, "largest change of each joint's command per second (N m/s): "
          "the command moves toward the computed torque by at most this times the control period "
          "per tick; 0: off. The safe command is never delayed", in_range(0.0, MAX_GAIN),
          float_range=(0.0, MAX_GAIN)),
        S("latency_compensation", True, "realtime mode: predict the state to stamp + measured "
          "latency + command_delay and sample the reference there"),
        S("command_delay", 0.0005, "realtime mode: s from a command's publication to when the "
          "driver applies it (transport + on average half a driver cycle)", in_range(0.0, 0.1),
          float_range=(0.0, 0.1)),
        S("stale_periods", 10, "realtime/timer: missed driver periods (observed state period) "
          "after which the input is stale and the safe command is sent", integer_in(1, 100000),
          int_range=(1, 100000)),
        S("stale_timeout_min", 0.05, "realtime/timer: floor (s) of the stale timeout (sim time "
          "with use_sim_time); also the oldest wrench (stamp age) a tick uses",
          in_range(0.001, 60.0), float_range=(0.001, 60.0)),
        S("safe_command", "zero_torque", "what a stale input, a singular state or a non-finite "
          "torque gets: zero_torque | hold (gravity compensation + joint damping hold_damping)",
          one_of(SAFE_COMMANDS), constraints=" | ".join(SAFE_COMMANDS)),
        S("hold_damping", [10.0, 5.0, 1.0], "joint damping D (N m s/rad, joints order) of the hold "
          "safe command", per_joint_check(joints, [MAX_DAMPING] * n, "damping", allow_zero=True,
                                          upper_name="the sanity bound"),
          constraints=f"{n} values in [0, {MAX_DAMPING:g}]"),
        S("stop_ramp_time", 0.1, "deactivate: s during which every tick still gets the safe "
          "command (at least one), then no command (lockstep: sim time of the tick stamps; "
          "realtime/timer: the watchdog's clock)", in_range(0.0, MAX_STOP_RAMP_TIME, low_open=True),
          float_range=(0.0, MAX_STOP_RAMP_TIME), constraints=f"0 < s <= {MAX_STOP_RAMP_TIME:g}"),
        S("join_max_speed", 0.55, "task speed limit (m/s) of a join to a late, far or new "
          "reference (the target's own speed at the join's ends is allowed)",
          in_range(0.0, 100.0, low_open=True), float_range=(0.0, 100.0)),
        S("join_max_acceleration", 3.0, "task acceleration limit (m/s^2) of a join",
          in_range(0.0, 1000.0, low_open=True), float_range=(0.0, 1000.0)),
        S("join_position_tolerance", 0.001, "a new target within this distance (m) of the arm "
          "(and join_velocity_tolerance) is tracked as is, without a join", in_range(0.0, 1.0),
          float_range=(0.0, 1.0)),
        S("join_velocity_tolerance", 0.01, "... and within this velocity difference (m/s)",
          in_range(0.0, 10.0), float_range=(0.0, 10.0)),
        S("ft_sign", "on_environment", "what the wrench's force is: on_environment (exerted by the "
          "end-effector on the environment, the paper's f) | on_sensor (exerted on the sensor)",
          one_of(FT_SIGNS), constraints=" | ".join(FT_SIGNS)),
        S("ft_bias", [0.0] * 6, "sensor bias subtracted from every wrench (fx fy fz tx ty tz, in "
          "its own frame); set by ~/zero_ft_sensor", finite_list_check(6, MAX_BIAS),
          constraints=f"6 values within +-{MAX_BIAS:g}"),
        S("input_reliability", "auto", "QoS reliability of the /joint_states and /ft_sensor/wrench "
          "subscriptions: auto (reliable in lockstep, best_effort otherwise: the newest state, not "
          "a backlog) | reliable | best_effort (matches any publisher)",
          one_of(RELIABILITIES), True, constraints=" | ".join(RELIABILITIES)),
    ]
