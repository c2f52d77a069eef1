"""idic_controller's parameters (after the model parameters of ``contract/model.py``).

:func:`controller_parameters` gives one Spec per parameter for the loaded arm; the checks
across parameters are :func:`controller_cross_check`'s. Table: docs/nodes.md (generated).
"""

from __future__ import annotations

import math

import numpy as np

from ddarm_idic.core.controller import WEIGHTINGS
from ddarm_idic.core.decomposition import BASES
from ddarm_idic.core.impedance_frame import IMPEDANCE_FRAMES, frame_unavailable
from ddarm_idic.core.laws import DEFAULT_LAW, LAW_DESCRIPTIONS, LAWS
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.payload import MAX_PAYLOAD_COM, MAX_PAYLOAD_MASS
from ddarm_idic.core.pose_path import LIMIT_RANGES, check_limit_pair
from ddarm_idic.runtime.envelope import (
    MAX_COORDINATE,
    MAX_SPEED,
    EnvelopeLimits,
    tilt_axis_check,
    workspace_cross_check,
    wrench_limit_check,
)
from ddarm_idic.runtime.gain_staging import MAX_GAIN, gain_check, payload_check
from ddarm_idic.runtime.law_choice import law_cross_check
from ddarm_idic.runtime.safe_command import SAFE_COMMANDS
from ddarm_idic.runtime import safety_latch as L
from ddarm_idic.runtime.stop_ramp import MAX_STOP_RAMP_TIME
from ddarm_idic.runtime.target_stream import TWIST_TIMEOUT_S, StreamLimits
from ddarm_idic.runtime.wrench_intake import FT_SIGNS

from . import topics
from .parameters import Spec, finite_list, in_range, integer_in, one_of, per_joint

NODE_NAME = "idic_controller"
MODES = ("lockstep", "realtime", "timer")
MODEL_SOURCES = ("urdf_path", "robot_description")
RELIABILITIES = ("auto", "reliable", "best_effort")
#: Values of the deprecated ``weighting``: empty (the metric of controller_law) or a metric.
WEIGHTING_VALUES = ("",) + WEIGHTINGS
#: Sanity bounds of hold_damping (N m s/rad) and ft_bias (N, N m).
MAX_DAMPING = 1e6
MAX_BIAS = 1e6
#: Range of twist_timeout (s).
TWIST_TIMEOUT_RANGE = (0.0, 60.0)
#: The limits of the safety envelope (docs/safety.md): while ``limits_read_only`` is true, a
#: set_parameters on any of them is refused with the reason (ddarm_idic/ros/safety_services.py).
#: How the envelope's warnings name the sources of the target (runtime/envelope.py).
#: (the streamed targets by their private names: the node's name may be remapped).
SOURCE_TOPICS = {"reference": topics.REFERENCE.name, "target_pose": "~/target_pose",
                 "target_twist": "~/target_twist"}
ENVELOPE_LIMITS = ("workspace_min", "workspace_max", "max_tilt", "tilt_axis",
                   "max_wrench_reference", "max_cartesian_speed",
                   "max_contact_force", "contact_force_periods", "max_measured_speed")


def controller_cross_check(values: dict):
    """The checks across parameters: controller_law with weighting, workspace_min below
    workspace_max (None: consistent)."""
    return law_cross_check(values) or workspace_cross_check(values)


def envelope_parameters() -> list:
    """The Specs of the envelope's reference limits (docs/safety.md "Envelope: references")."""
    d = EnvelopeLimits()
    box = ("the task's position rows only (x, y for the planar arm: z is ignored); every "
           "reference (/idic/reference, its joins, ~/target_pose, ~/target_twist) is clamped "
           "into the box, a ~/target_pose goal onto its boundary (docs/safety.md)")
    return [
        Spec("workspace_min", list(d.workspace_min), "lower corner (m, base_frame, x y z) of the "
             f"workspace box; {box}", finite_list(3, MAX_COORDINATE),
             constraints=f"3 values within +-{MAX_COORDINATE:g}, below workspace_max"),
        Spec("workspace_max", list(d.workspace_max), "upper corner (m, base_frame, x y z) of the "
             "workspace box", finite_list(3, MAX_COORDINATE),
             constraints=f"3 values within +-{MAX_COORDINATE:g}, above workspace_min"),
        Spec("max_tilt", d.max_tilt, "tasks with orientation rows: the largest angle (rad) "
             "between the tool axis and its base direction (tilt_axis) of R_d; R_d is turned "
             "onto that cone; pi: no limit", in_range(0.0, math.pi), range=(0.0, math.pi)),
        Spec("tilt_axis", list(d.tilt_axis), "the tool axis (end-effector frame) then the base "
             "direction it is measured from (base_frame), 3 values each, normalised (default: "
             "the tool's z from the base's -z, a hand pointing down)", tilt_axis_check,
             constraints=f"6 values within +-{MAX_COORDINATE:g}, neither half zero"),
        Spec("max_wrench_reference", list(d.max_wrench_reference), "largest norm of the wrench "
             "reference's force (N) on the position rows, then of its torque (N m) on the "
             "orientation rows: f_d scaled down to them", wrench_limit_check,
             constraints="2 values in (0, 1e6]"),
        Spec("max_cartesian_speed", d.max_cartesian_speed, "largest end-effector speed (m/s) of "
             "the reference whatever its source: caps the streams' translation speed, and a "
             "governor follows a faster path or join within it (join_max_acceleration)",
             in_range(0.0, MAX_SPEED, low_open=True), range=(0.0, MAX_SPEED)),
    ]


def target_limit_spec(name, what, units):
    """The Spec of target_max_<name> (the streamed targets' limits): two values, translation
    then rotation."""
    low, high = LIMIT_RANGES[name]
    return Spec(
        f"target_max_{name}", [float(v) for v in getattr(StreamLimits(), name)],
        f"streamed targets (~/target_pose, ~/target_twist): {what} limits of the reference, "
        f"translation ({units[0]}) then rotation ({units[1]}), norms; used from the next plan, "
        "from the current reference state (no jump)",
        lambda value: check_limit_pair(name, value),
        constraints=f"2 values, each in [{low:g}, {high:g}]")

#: Declared before the model is loaded (it says where the model comes from).
MODEL_SOURCE = Spec(
    "model_source", "urdf_path", "where the arm model comes from: urdf_path (the file; empty: "
    "the package's) | robot_description (the URDF on the robot_description topic, "
    "std_msgs/String, transient local, as robot_state_publisher serves it)",
    one_of(MODEL_SOURCES), True, constraints=" | ".join(MODEL_SOURCES))


#: Declared when the node is created, before any configure (the rest: at configure).
AUTOSTART = Spec(
    "autostart", True, "configure and activate when the node starts (what ros2 run always "
    "did); false: a managed start, the node waits unconfigured for ros2 lifecycle set "
    "configure, activate (docs/nodes.md Lifecycle)", read_only=True)


def root_frame_check(arm):
    """The check of ``base_frame``: the model's fixed root frame."""

    def check(value):
        if value not in arm.frame_names():
            return f"'{value}' is not a frame of the model"
        frame = arm.model.frames[arm.model.getFrameId(value)]
        if frame.parentJoint != 0 or not np.allclose(frame.placement.homogeneous, np.eye(4)):
            return f"'{value}' must be the fixed root frame of the model ({arm.base_frame})"
        return None

    return check


def frame_check(arm):
    """impedance_frame: one of IMPEDANCE_FRAMES; end_effector needs task rows closed under R."""

    def check(value):
        why = one_of(IMPEDANCE_FRAMES)(value)
        return why or (frame_unavailable(arm) if value == "end_effector" else None)

    return check


def controller_parameters(arm, joints, urdf_limits, base_frame_check=None) -> list:
    """Every parameter of idic_controller after the model parameters and ``model_source``
    (``joints`` order limits; ``base_frame_check`` default: :func:`root_frame_check`)."""
    m, n = arm.m, arm.n
    gains = f"{m * m} values (row-major) or {m} (diagonal); symmetric positive definite"
    gain_format = (
        "m x m row-major (rows in task order: position rows, then orientation rows), or m values "
        f"for a diagonal; finite, symmetric, positive definite, eigenvalues <= {MAX_GAIN:g}; the "
        "defaults fit m = 2 only (a pose task needs 6 or 36 values)")
    S = Spec
    return [
        AUTOSTART,
        S("base_frame", "base_link", "frame of the task coordinates, the reference and the "
          "published errors/forces; must be the model's fixed root frame "
          f"({arm.base_frame})", base_frame_check or root_frame_check(arm), True),
        S("mode", "lockstep", "lockstep: one tick per simulator tick state, a pure function of "
          "sim time | realtime (real arms): a tick on the first state at or after each control "
          "period, latency compensated | timer: a control_rate timer on the node clock (slower "
          "drivers)", one_of(MODES), True, constraints=" | ".join(MODES)),
        S("lock_memory", True, "realtime and timer: lock the process's pages into RAM after "
          "configure (mlockall, MCL_ONFAULT: nothing reserved is faulted in), as "
          "controller_manager does: a page the kernel reclaims stalls the tick that touches it "
          "again; needs ulimit -l (memlock) or CAP_IPC_LOCK, else a warning says what to raise "
          "(docs/real_arm.md). Lockstep: ignored", read_only=True),
        S("wait_for_reference", False, "lockstep: no tick before a valid /idic/reference has "
          "arrived (the simulator waits at its tick state meanwhile; the newest state is "
          "computed when the reference arrives, a warning every second after 2 s of wall time), "
          "so the run has the path from its first tick whatever the order of discovery; bringup "
          "and the launch file set it in lockstep. Other modes: ignored", read_only=True),
        S("control_rate", 250.0, "control rate (Hz): the tick period of every mode",
          in_range(0.0, 10000.0, low_open=True), True, (0.0, 10000.0)),
        S("alpha", 0.8, "force feedback ratio alpha of eq. 20 / 28 (0 < alpha <= 1; eq. 28: "
          "(1 - alpha) J^T f)", in_range(0.0, 1.0, low_open=True), range=(0.0, 1.0),
          constraints="0 < alpha <= 1"),
        S("Bd", [60.0, 0.0, 0.0, 60.0], "desired task damping B_d (N s/m, N m s/rad on "
          f"orientation rows, eq. 30): {gain_format}", gain_check(m), constraints=gains),
        S("Kd", [900.0, 0.0, 0.0, 900.0], "desired task stiffness K_d (N/m, N m/rad on "
          f"orientation rows, eq. 30): {gain_format}", gain_check(m), constraints=gains),
        S("beta_N", 20.0, "null-space velocity gain beta_N (1/s, B_N = beta_N Lambda_N, eq. 29)",
          in_range(0.0, MAX_GAIN, low_open=True), range=(0.0, MAX_GAIN), constraints="> 0"),
        S("kappa", 100.0, "gain kappa of the objective's gradient in the null velocity "
          "reference (section 5); 0: null motion only damped", in_range(0.0, MAX_GAIN),
          range=(0.0, MAX_GAIN), constraints=">= 0"),
        S("gain_ramp_time", 0.5, "s of tick time (sim time in lockstep) over which a runtime "
          "change of alpha, Bd, Kd, beta_N, kappa is ramped (3 tau^2 - 2 tau^3, SPD throughout; "
          "a change during a ramp restarts it from the current gains); 0: a step at the next tick",
          in_range(0.0, 60.0), range=(0.0, 60.0)),
        S("impedance_frame", "base", "frame of Bd and Kd: base | end_effector (on the hand's axes, "
          "rotated into the base at every tick, K = R K_ee R^T, R the task rows of diag(R_ee, "
          "R_ee); needs task rows R maps onto themselves)", frame_check(arm), True,
          constraints=" | ".join(IMPEDANCE_FRAMES)),
        S("objective", "manipulability", "secondary objective whose gradient the null motion "
          "climbs (x_Nd' = kappa Lambda_N^-1 V^T grad p): manipulability (the paper's) | "
          "joint_centre (the joints toward mid-range) | joint_limits (away from the URDF limits)",
          one_of(OBJECTIVES), True, constraints=" | ".join(OBJECTIVES)),
        S("null_basis", "euclidean", "normalisation of the null basis V: euclidean (V^T V = I, "
          "the paper's) | weighted (V^T W V = I; with W = H, Lambda_N = I: better conditioned on "
          "7-joint arms, what the Panda runs)", one_of(BASES), True,
          constraints=" | ".join(BASES)),
        S("controller_law", DEFAULT_LAW, "the control law (docs/why_idic.md): " + " | ".join(
            f"{name} ({LAW_DESCRIPTIONS[name]})" for name in LAWS) + "; the warm-up runs this "
          "law's tick before the first state", one_of(LAWS), True, constraints=" | ".join(LAWS)),
        S("weighting", "", "deprecated, use controller_law: empty (the metric W of "
          "controller_law) | inertia (W = H) | identity (W = I: with controller_law idic, the "
          "older spelling of identity_weighting; switches between the two at runtime); a metric "
          "that contradicts controller_law is a start-up error or a rejected set; a non-empty "
          "value logs a deprecation warning", one_of(WEIGHTING_VALUES),
          constraints="'' | " + " | ".join(WEIGHTINGS)),
        S("torque_limits", [200.0, 100.0, 40.0], "torque limit (N m) per joint in joints order; "
          "the command is clipped to +-limit", per_joint(joints, urdf_limits),
          constraints=f"{n} values, 0 < limit <= URDF effort limit {list(urdf_limits)}"),
        S("use_force_feedback", True, "use the measured wrench as f (eq. 28); false: f = 0 and "
          "no waiting for the wrench"),
        S("torque_rate_limit", 0.0, "largest change of each joint's command per second (N m/s): "
          "the command moves toward the computed torque by at most this times the control "
          "period per tick, starting from zero; 0: off. The safe command is never delayed (the "
          "ramp restarts from it)", in_range(0.0, MAX_GAIN), range=(0.0, MAX_GAIN)),
        S("latency_compensation", True, "realtime mode: predict the state to stamp + measured "
          "latency + command_delay and sample the reference there"),
        S("command_delay", 0.0005, "realtime mode: s from a command's publication to when the "
          "driver applies it (transport + on average half a driver cycle)", in_range(0.0, 0.1),
          range=(0.0, 0.1)),
        S("max_driver_period", 0.003, "realtime/timer: the longest driver state period (s) the "
          "gains tolerate (a command acts at least one driver period after its state; the "
          "paper's gains: 500 Hz tracks, 250 Hz diverges); measured before the first command "
          "after an activation; longer: no command (the safe command once commanding), the "
          "reason on ~/status; 0 (or use_sim_time: a simulator): not checked",
          in_range(0.0, 1.0), range=(0.0, 1.0)),
        S("stale_periods", 10, "realtime/timer: missed driver periods (observed state period) "
          "after which the input is stale and the safe command is sent", integer_in(1, 100000),
          range=(1, 100000)),
        S("stale_timeout_min", 0.05, "realtime/timer: floor (s) of the stale timeout (sim time "
          "with use_sim_time); also the oldest wrench (stamp age) a tick uses",
          in_range(0.001, 60.0), range=(0.001, 60.0)),
        S("safe_command", "zero_torque", "what a stale input, a singular state or a non-finite "
          "torque gets: zero_torque | hold (gravity compensation + joint damping hold_damping)",
          one_of(SAFE_COMMANDS), constraints=" | ".join(SAFE_COMMANDS)),
        S("hold_damping", [10.0, 5.0, 1.0], "joint damping D (N m s/rad, joints order) of the "
          "hold safe command", per_joint(joints, [MAX_DAMPING] * n, "damping", allow_zero=True,
                                         upper_name="the sanity bound"),
          constraints=f"{n} values in [0, {MAX_DAMPING:g}]"),
        S("stop_ramp_time", 0.1, "deactivate: s during which every tick still gets the safe "
          "command (at least one), then no command (lockstep: sim time of the tick stamps; "
          "realtime/timer: the watchdog's clock)", in_range(0.0, MAX_STOP_RAMP_TIME, low_open=True),
          range=(0.0, MAX_STOP_RAMP_TIME), constraints=f"0 < s <= {MAX_STOP_RAMP_TIME:g}"),
        S("join_max_speed", 0.55, "task speed limit (m/s) of a join to a late, far or new "
          "reference (the target's own speed at the join's ends is allowed); with orientation "
          "rows on the norm of (v, rotation-vector rate), m/s and rad/s together",
          in_range(0.0, 100.0, low_open=True), range=(0.0, 100.0)),
        S("join_max_acceleration", 3.0, "task acceleration limit (m/s^2) of a join (likewise)",
          in_range(0.0, 1000.0, low_open=True), range=(0.0, 1000.0)),
        S("join_position_tolerance", 0.001, "a new target within this distance (m) of the arm "
          "(and join_velocity_tolerance) is tracked as is, without a join", in_range(0.0, 1.0),
          range=(0.0, 1.0)),
        S("join_velocity_tolerance", 0.01, "... and within this velocity difference (m/s)",
          in_range(0.0, 10.0), range=(0.0, 10.0)),
        S("ft_sign", "on_environment", "what the wrench's force is: on_environment (exerted by "
          "the end-effector on the environment, the paper's f, the simulator's) | on_sensor "
          "(exerted on the sensor, what an F/T sensor reports)", one_of(FT_SIGNS),
          constraints=" | ".join(FT_SIGNS)),
        S("ft_bias", [0.0] * 6, "sensor bias subtracted from every wrench (fx fy fz tx ty tz, "
          "in its own frame); set by ~/zero_ft_sensor", finite_list(6, MAX_BIAS),
          constraints=f"6 values within +-{MAX_BIAS:g}"),
        target_limit_spec("velocity", "speed", ("m/s", "rad/s")),
        target_limit_spec("acceleration", "acceleration", ("m/s^2", "rad/s^2")),
        target_limit_spec("jerk", "jerk", ("m/s^3", "rad/s^3")),
        S("twist_timeout", TWIST_TIMEOUT_S, "~/target_twist: s (of the tick clock: sim time in "
          "lockstep) without a twist after which the reference comes to rest within the limits",
          in_range(*TWIST_TIMEOUT_RANGE, low_open=True), range=TWIST_TIMEOUT_RANGE),
        S("ft_tool_compensation", False, "subtract the declared payload's static wrench as the "
          "sensor sees it at each q (-m g in the sensor frame, per orientation) from the F/T "
          "reading, and from the readings ~/zero_ft_sensor averages"),
        S("payload_mass", 0.0, "mass (kg) of a tool on the end-effector, added to the model's "
          "last body (gravity, H, Lambda, the decomposition); a change is ramped in like the "
          "gains, over gain_ramp_time", payload_check("mass"), range=(0.0, MAX_PAYLOAD_MASS)),
        S("payload_com", [0.0, 0.0, 0.0], "the payload's centre of mass (m, end-effector frame)",
          payload_check("com"), constraints=f"3 values within +-{MAX_PAYLOAD_COM:g}"),
        S("payload_inertia", [0.0] * 6, "the payload's inertia about its centre of mass (kg m^2, "
          "end-effector axes: ixx iyy izz ixy ixz iyz)", payload_check("inertia"),
          constraints="6 values, positive semi-definite, triangle inequality"),
        S("singular_threshold", 0.0, "sigma_0 (units of J: m on position rows): where "
          "sigma_min(J) < sigma_0 the controller damps Lambda and V', damps and springs back the "
          "joint directions the task loses, fades the null reference and warns (throttled) with "
          "sigma_min and m(q); 0: off (docs/equations.md)", in_range(0.0, 10.0),
          range=(0.0, 10.0)),
        S("null_speed_limit", 0.0, "soft limit (rad/s) of the null reference's joint speed "
          "|V x_Nd'|; 0: off", in_range(0.0, 100.0), range=(0.0, 100.0)),
        S("null_ramp_time", 0.0, "s over which kappa is ramped in (C2) whenever the null motion "
          "toward the objective starts (first tick, a reference after a hold, a restart); 0: off",
          in_range(0.0, 60.0), range=(0.0, 60.0)),
        S("input_reliability", "auto", "QoS reliability of the /joint_states and "
          "/ft_sensor/wrench subscriptions: auto (reliable in lockstep, best_effort otherwise: "
          "the newest state, not a backlog) | reliable | best_effort (matches any publisher)",
          one_of(RELIABILITIES), True, constraints=" | ".join(RELIABILITIES)),
        *envelope_parameters(),
        S("limits_read_only", True, "the envelope's limits (" + ", ".join(ENVELOPE_LIMITS)
          + ") cannot be changed at runtime: a set_parameters on one is refused with the reason; "
          "false: they can (docs/safety.md)", read_only=True),
        S("max_contact_force", L.DEFAULT_MAX_CONTACT_FORCE, "N: a measured contact force |f| "
          "(the wrench the controller uses, after ft_sign, ft_bias and tool compensation; its "
          "force rows) above it for contact_force_periods consecutive ticks stops the controller: "
          "the safe command, latched until ~/resume; 0: off (docs/safety.md)",
          in_range(0.0, L.MAX_CONTACT_FORCE), range=(0.0, L.MAX_CONTACT_FORCE)),
        S("contact_force_periods", L.DEFAULT_CONTACT_FORCE_PERIODS, "consecutive ticks with |f| "
          "above max_contact_force that stop the controller",
          integer_in(1, L.MAX_CONTACT_FORCE_PERIODS), range=(1, L.MAX_CONTACT_FORCE_PERIODS)),
        S("max_measured_speed", L.DEFAULT_MAX_MEASURED_SPEED, "m/s: a measured end-effector speed "
          "|J_v(q) q'| (the origin of ee_frame, base frame) above it stops the controller: the "
          "safe command, latched until ~/resume; 0: off (docs/safety.md)",
          in_range(0.0, L.MAX_MEASURED_SPEED), range=(0.0, L.MAX_MEASURED_SPEED)),
    ]
