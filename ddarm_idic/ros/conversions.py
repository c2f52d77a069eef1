"""Message <-> array conversions of the idic_controller node (docs/nodes.md, docs/interfaces.md).

A /idic/reference trajectory into the runtime's reference, a JointState and a WrenchStamped into
the numbers the runtime takes (a streamed PoseStamped and TwistStamped too), the runtime's
status into a diagnostic_msgs/DiagnosticStatus.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from trajectory_msgs.msg import MultiDOFJointTrajectory

from ddarm_idic.core.reference import ReferenceError, SampledReference
from ddarm_idic.ros.parameters import duration_to_ns, stamp_to_ns
from ddarm_idic.runtime.pose_reference import PoseReference, SampledRotation

#: | |q| - 1 | allowed for the unit quaternion R_d of a reference point.
QUATERNION_TOLERANCE = 1e-6
#: DiagnosticStatus level of each runtime status level.
LEVELS = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}


def reference_from_message(msg: MultiDOFJointTrajectory, arm, base_frame: str):
    """(start time ns, reference) of a /idic/reference message; ReferenceError if invalid.

    Every point needs transforms[0] (translation = p_d), velocities[0].linear (p_d') and
    accelerations[0].linear (p_d''); the task's position rows of them are used.  A task with
    orientation rows also reads transforms[0].rotation (R_d, a unit quaternion),
    velocities[0].angular (omega_d) and accelerations[0].angular (omega_d'), base frame: the
    reference is then a :class:`~ddarm_idic.runtime.pose_reference.PoseReference`, else a
    :class:`~ddarm_idic.core.reference.SampledReference`.  The frame must be the base frame
    (or empty).
    """
    frame = msg.header.frame_id
    if frame not in ("", base_frame):
        raise ReferenceError(f"frame_id '{frame}' is not the base frame '{base_frame}'")
    if not msg.points:
        raise ReferenceError("the trajectory has no points")
    count = len(msg.points)
    times = np.empty(count)
    xyz = np.empty((3, count, 3))
    orientation = arm.has_orientation
    if orientation:
        rotations = np.empty((count, 3, 3))
        angular = np.empty((2, count, 3))
    for i, point in enumerate(msg.points):
        if not point.transforms or not point.velocities or not point.accelerations:
            raise ReferenceError(
                f"point {i} needs transforms, velocities and accelerations "
                f"(has {len(point.transforms)}, {len(point.velocities)}, "
                f"{len(point.accelerations)})"
            )
        times[i] = duration_to_ns(point.time_from_start) * 1e-9
        tr = point.transforms[0].translation
        v, a = point.velocities[0].linear, point.accelerations[0].linear
        xyz[0, i] = (tr.x, tr.y, tr.z)
        xyz[1, i] = (v.x, v.y, v.z)
        xyz[2, i] = (a.x, a.y, a.z)
        if orientation:
            rotations[i] = rotation_from_quaternion(point.transforms[0].rotation, i)
            w, dw = point.velocities[0].angular, point.accelerations[0].angular
            angular[0, i] = (w.x, w.y, w.z)
            angular[1, i] = (dw.x, dw.y, dw.z)
    axes = np.asarray(arm.position_axes)
    if not orientation:
        reference = SampledReference(times, xyz[0][:, axes], xyz[1][:, axes], xyz[2][:, axes])
        return stamp_to_ns(msg.header.stamp), reference
    position = (SampledReference(times, xyz[0][:, axes], xyz[1][:, axes], xyz[2][:, axes])
                if axes.size else None)
    rotation = SampledRotation(times, rotations, angular[0], angular[1])
    return stamp_to_ns(msg.header.stamp), PoseReference(position, rotation, arm.m)


def rotation_from_quaternion(q, index: int) -> np.ndarray:
    """R of the geometry_msgs/Quaternion ``q``; ReferenceError unless finite and of unit norm
    (within QUATERNION_TOLERANCE: (0, 0, 0, 0) is no rotation)."""
    values = np.array((q.x, q.y, q.z, q.w), dtype=float)
    norm = float(np.linalg.norm(values))
    if not np.all(np.isfinite(values)) or abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise ReferenceError(
            f"rotation of point {index} is not a unit quaternion (|q| = {norm:.6g}); a task with "
            "orientation rows needs R_d in transforms[0].rotation")
    return np.asarray(pin.Quaternion(values[3], values[0], values[1], values[2]).toRotationMatrix())


def state_arrays(msg):
    """(names, positions, velocities) of a sensor_msgs/JointState."""
    return msg.name, msg.position, msg.velocity


def wrench_reading(msg):
    """(frame_id, force xyz, torque xyz, stamp ns) of a geometry_msgs/WrenchStamped."""
    fv, tv = msg.wrench.force, msg.wrench.torque
    return (msg.header.frame_id, (fv.x, fv.y, fv.z), (tv.x, tv.y, tv.z),
            stamp_to_ns(msg.header.stamp))


def pose_target(msg):
    """(frame_id, position xyz, quaternion xyzw) of a geometry_msgs/PoseStamped."""
    p, o = msg.pose.position, msg.pose.orientation
    return msg.header.frame_id, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w)


def twist_target(msg):
    """(frame_id, linear xyz, angular xyz) of a geometry_msgs/TwistStamped."""
    v, w = msg.twist.linear, msg.twist.angular
    return msg.header.frame_id, (v.x, v.y, v.z), (w.x, w.y, w.z)


def diagnostic_status(status, name: str) -> DiagnosticStatus:
    """A :class:`~ddarm_idic.runtime.status.ControllerStatus` as a DiagnosticStatus ``name``."""
    return DiagnosticStatus(
        level=LEVELS[status.level], name=name, message=status.message, hardware_id="",
        values=[KeyValue(key=key, value=value) for key, value in status.values()])
