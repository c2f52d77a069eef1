"""The simulator's parameters (after the model parameters of ``contract/model.py``).

:func:`simulator_parameters` gives one Spec per parameter for the loaded arm (the lengths and
frames its checks accept); :func:`simulator_cross_check` checks values against each other.
Table: docs/nodes.md (generated).
"""

from __future__ import annotations

from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.payload import MAX_PAYLOAD_MASS, payload_problem
from ddarm_idic.core.simulation import INTEGRATORS

from . import topics as T
from .parameters import (
    Spec, direction, empty_or, finite, in_range, length, non_negative, one_of, positive,
    unit_quaternion,
)
from .recorder import STORAGES, absolute_names

NODE_NAME = "simulator"
MODES = ("lockstep", "realtime")
STAMP_CLOCKS = ("sim", "system")
TIMEOUT_ACTIONS = ("wait", "zero_torque")
PUBLISHED_TOPICS = tuple(topic.name for topic in T.SIMULATOR_PUBLISHED)


def published_topics_check(value):
    unknown = [t for t in value if t not in PUBLISHED_TOPICS]
    if unknown:
        return f"{unknown} not among the simulator's topics {list(PUBLISHED_TOPICS)}"
    return None


def simulator_parameters(arm) -> list:
    """Every parameter of the simulator after the model parameters, for the model ``arm``."""
    n, task_m = arm.n, len(arm.position_axes)

    def frame_check(value):
        return None if arm.model.existFrame(value) else f"frame '{value}' is not in the model"

    S = Spec
    return [
        S("integration_rate", 25000.0, "integration steps per second of sim time (Hz); 1e9 / "
          "rate must be a whole number of ns", positive, True, (1.0, 1.0e6)),
        S("control_rate", 250.0, "lockstep tick and /clock rate (Hz); integration_rate / "
          "control_rate must be an integer", positive, True, (1.0, 1.0e5)),
        S("integrator", "semi_implicit_euler", f"integration scheme: {' | '.join(INTEGRATORS)}",
          one_of(INTEGRATORS), True, constraints=" | ".join(INTEGRATORS)),
        S("mode", "lockstep", "lockstep (wait for a command at every tick) | realtime (paced to "
          "the wall clock)", one_of(MODES), True, constraints=" | ".join(MODES)),
        S("stamp_clock", "sim", "realtime mode: sim (states stamped with sim time, /clock "
          "published) | system (a hardware loop: stamped with the system-clock time they "
          "describe, no /clock, the newest command taken at the wall time of every 1 ms driver "
          "period)", one_of(STAMP_CLOCKS), True, constraints=" | ".join(STAMP_CLOCKS)),
        S("lockstep_timeout", 1.0, "s of wall time without a command at a tick before "
          "on_lockstep_timeout applies", non_negative, range=(0.0, 3600.0)),
        S("on_lockstep_timeout", "wait", "wait (sim time frozen, tick re-published, throttled "
          "warning) | zero_torque (the next control period runs with zero torque)",
          one_of(TIMEOUT_ACTIONS), constraints=" | ".join(TIMEOUT_ACTIONS)),
        S("duration", 0.0, "s of sim time after which the node logs a summary and exits 0; 0 "
          "runs forever", non_negative, range=(0.0, 1.0e7)),
        S("initial_ee_position", [0.2, 0.0], "end-effector start point (the task's position "
          "rows, m); q0 is the optimum of initial_objective on the self-motion there",
          length(task_m, finite), True),
        S("initial_ee_orientation", [], "start orientation of the end-effector frame (a unit "
          "quaternion x, y, z, w in the base frame) for a task with orientation rows; empty for "
          "a position task", empty_or(unit_quaternion), True, type="double_array"),
        S("initial_objective", "manipulability", f"objective whose null-space optimum is q0 "
          f"({' | '.join(OBJECTIVES)}): the controller's objective, so that the null motion "
          "starts at rest", one_of(OBJECTIVES), True, constraints=" | ".join(OBJECTIVES)),
        S("initial_seed", [], "joint positions (model order) the optimum is searched from; "
          "empty: the named arm's (the Panda's ready posture) or the planar arm's elbow "
          "configuration", empty_or(length(n, finite)), True, type="double_array"),
        S("initial_joint_positions", [], "explicit q0 (rad, model joint order); empty: optimum "
          "at initial_ee_position", empty_or(length(n, finite)), True, type="double_array"),
        S("wall_enabled", True, "whether the wall (contact) exists"),
        # bounded: a wall at -1e300 m would push K_e * 1e300 N (inf, then NaN) on the arm
        S("wall_position", 0.65, "the paper's wall surface: x (along the first task axis) in m, "
          "[-1000, 1000]; used when wall_normal is empty", in_range(-1000.0, 1000.0)),
        S("wall_point", [], "a point of the contact plane (base frame, m, 3 values); empty with "
          "wall_normal: the paper's wall at wall_position; both or neither",
          empty_or(length(3, in_range(-1000.0, 1000.0))), type="double_array"),
        S("wall_normal", [], "normal of the contact plane (base frame, 3 values, normalised), "
          "pointing into the obstacle: the end-effector origin is free where normal . (p - "
          "point) <= 0, beyond it f = K_e depth normal; empty with wall_point: the paper's wall",
          empty_or(direction(1e6)), type="double_array"),
        S("wall_stiffness", 200000.0, "wall contact stiffness K_e (N/m), >= 0", non_negative,
          range=(0.0, 1.0e9)),
        S("driver_rate_copies", True, "publish the tick's state and wrench again on "
          "/simulator/driver_rate/* (the simulated setup's controller inputs); bringup turns "
          "them on once the controller has its reference"),
        S("wait_for_peers", False, "realtime mode: start the clock only once a controller is "
          "matched (a publisher of /effort_controller/commands, a subscriber of the states it "
          "takes) and, with sim stamps, /clock has two subscribers (controller and trajectory "
          "node): a real-time run does not begin before discovery has connected its nodes "
          "(bringup sets it)", read_only=True),
        S("wait_for_subscribers", [], "topics of this node's publishers (/joint_states, "
          "/ft_sensor/wrench, /clock, /simulator/driver_rate/*) that must each have a matched "
          "subscription before anything is published (no t = 0 state, no /clock), so that a "
          "recorder started with the simulator gets every step whatever discovery's timing; the "
          "wait is logged every 5 s; any subscriber counts, so name topics only the recorder "
          "reads: bringup --record-over-dds sets the 25 kHz topics the recorder records; empty: no "
          "wait",
          published_topics_check, True, type="string_array"),
        S("wrench_frame", "ee_link", "frame /ft_sensor/wrench is expressed in (the force acts at "
          "the ee_frame origin)", frame_check, True),
        S("payload_mass", 0.0, "kg of a tool the simulated arm carries on its end-effector "
          "(unknown to the controller unless declared there too); the F/T wrench then includes "
          "the force that holds and accelerates it, m (a_c - g)",
          lambda v: payload_problem(v, (0.0,) * 3, (0.0,) * 6), True, (0.0, MAX_PAYLOAD_MASS)),
        S("payload_com", [0.0, 0.0, 0.0], "its centre of mass (m, end-effector frame)",
          lambda v: payload_problem(0.0, v, (0.0,) * 6), True),
        S("payload_inertia", [0.0] * 6, "its inertia about the centre of mass (kg m^2, "
          "end-effector axes: ixx iyy izz ixy ixz iyz; positive semi-definite, triangle "
          "inequality)", lambda v: payload_problem(0.0, (0.0,) * 3, v), True),
        S("record", "", "bag folder to record into from this process (in-process recording, "
          "docs/recording.md): /joint_states and /ft_sensor/wrench go to the bag writer as the "
          "bytes published, every step with its stamp, no DDS in between; the other "
          "record_topics are subscribed as the recorder does. The recorder's rules for the "
          "path (never overwritten; a missing or unwritable folder is refused: exit code 2); "
          "empty: no recording (bringup --record sets it)", read_only=True),
        S("record_topics", [], "topics of the in-process recording (absolute names); empty: the "
          "recorder's default topics", empty_or(absolute_names), True, type="string_array"),
        S("record_storage", "mcap", "storage plugin of the in-process recording",
          one_of(STORAGES), True, constraints=" | ".join(STORAGES)),
    ]


def simulator_cross_check(values: dict):
    """Why these values contradict each other, or None."""
    if (len(values["wall_point"]) == 0) != (len(values["wall_normal"]) == 0):
        return ("wall_point and wall_normal go together: both 3 values (a contact plane) or "
                "both empty (the paper's wall at wall_position)")
    ratio = values["integration_rate"] / values["control_rate"]
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        return (
            f"integration_rate / control_rate must be a positive integer, got "
            f"{values['integration_rate']:g} / {values['control_rate']:g} = {ratio:g}"
        )
    if abs(1e9 / values["integration_rate"] - round(1e9 / values["integration_rate"])) > 1e-6:
        return "integration_rate must give a step of an integer number of nanoseconds"
    return None
