"""`trajectory`: publishes the paper's quintic circle (section 5), or a path of poses, on
``/idic/reference``.

The path is :class:`ddarm_idic.core.trajectory.CirclePath` (``center`` of 2 values: the
paper's planar circle, z = 0) or :class:`ddarm_idic.core.trajectory.SpatialCircle`
(``center`` of 3 values: the circle in the plane through it with ``normal``), with the
orientation ``orientation`` fixed or slerped to ``end_orientation`` on the same timing law,
sampled at ``sample_rate`` from 0 to ``duration`` (both ends included) as a
trajectory_msgs/MultiDOFJointTrajectory: ``joint_names = ["ee"]``, every point with
transforms[0] (translation p_d, rotation R_d as a unit quaternion), velocities[0]
(linear p_d', angular omega_d), accelerations[0] (linear p_d'', angular omega_d'), all in
the base frame, and time_from_start; ``header.stamp`` is the path's start time and
``header.frame_id`` the frame the points are given in.  With the defaults (identity
orientation) the rotation is the identity and the angular parts are 0, as before.  QoS: RELIABLE + TRANSIENT_LOCAL, depth 1, so
a controller started later still gets the current path.

* At start-up the start time is now + ``start_delay`` on the node's clock.  With
  ``use_sim_time`` the node first waits for the first ``/clock`` message (the
  simulator's tick 0) so that "now" is the simulator's time, not 0.
* ``/trajectory/start`` (std_srvs/Trigger) restarts the path: start time = now +
  ``start_delay``.
* A parameter change (validated; rejected values keep the old ones) re-publishes
  the path with the new shape and the same start time; ``start_delay`` takes effect
  at the next (re)start.
* ``path: poses``: :class:`ddarm_idic.core.pose_path.PosePath` through ``path_poses``
  (x y z qx qy qz qw each) under ``path_max_velocity`` / ``_acceleration`` / ``_jerk``, its
  points every 1 / ``sample_rate`` s and at every pose.  A nav_msgs/Path on ``~/path`` (in
  ``frame_id``) replaces the published path, started at now + ``start_delay``, until ``path``
  or ``path_poses`` is set again; a bad one is rejected with a logged reason
  (docs/nodes.md#trajectory).
"""

from __future__ import annotations

import math
import signal
import sys

import numpy as np
import pinocchio as pin
import rclpy
from geometry_msgs.msg import Transform, Twist
from nav_msgs.msg import Path
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.task import Future
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from ddarm_idic.core.pose_path import PathError, PosePath, check_limit_pair, poses_from_flat
from ddarm_idic.core.trajectory import CirclePath, SpatialCircle
from ddarm_idic.ros.executors import make_executor
from ddarm_idic.ros import parameters as P

NODE_NAME = "trajectory"
REFERENCE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
MAX_POINTS = 100_000  # ~3 s to build in Python; 400 s of path at 250 Hz
PATH_QOS = QoSProfile(depth=1)  # RELIABLE, VOLATILE: matches any publisher of a Path
PATH_LIMITS = ("path_max_velocity", "path_max_acceleration", "path_max_jerk")


def sample_times_ns(duration: float, sample_rate: float) -> list:
    """Integer-ns times of the points: k / sample_rate for k = 0, 1, ... and ``duration`` last."""
    end = P.seconds_to_ns(duration)
    count = int(math.floor(duration * sample_rate + 1e-9))
    times = [P.seconds_to_ns(k / sample_rate) for k in range(count + 1)]
    times = [t for t in times if t < end]
    times.append(end)
    return times


def trajectory_message(path, sample_rate: float, start_ns: int, frame_id: str, orientation=None):
    """The MultiDOFJointTrajectory of ``path`` (a CirclePath, SpatialCircle or PosePath)
    starting at ``start_ns``; ``orientation``: what gives R_d, omega_d, omega_d'
    (``sample_orientation``; default: a SpatialCircle's or PosePath's own, else the identity
    at rest).  A PosePath has a point at every pose too (its ``knot_times_ns``)."""
    if orientation is None and isinstance(path, (SpatialCircle, PosePath)):
        orientation = path
    msg = MultiDOFJointTrajectory()
    P.set_stamp(msg.header.stamp, start_ns)
    msg.header.frame_id = frame_id
    msg.joint_names = ["ee"]
    points = []
    times = sample_times_ns(path.duration, sample_rate)
    knots = getattr(path, "knot_times_ns", None)
    if knots is not None:
        times = sorted(set(times[:-1]) | set(knots))  # the last time: the last knot itself
    for t_ns in times:
        x, dx, ddx = path.sample(t_ns * 1e-9)
        transform = Transform()
        transform.translation.x = float(x[0])
        transform.translation.y = float(x[1])
        velocity = Twist()
        velocity.linear.x = float(dx[0])
        velocity.linear.y = float(dx[1])
        acceleration = Twist()
        acceleration.linear.x = float(ddx[0])
        acceleration.linear.y = float(ddx[1])
        if len(x) == 3:
            transform.translation.z = float(x[2])
            velocity.linear.z = float(dx[2])
            acceleration.linear.z = float(ddx[2])
        if orientation is None:
            transform.rotation.w = 1.0
        else:
            R, w, dw = orientation.sample_orientation(t_ns * 1e-9)
            quaternion = pin.Quaternion(np.asarray(R)).normalized()
            rot = transform.rotation
            rot.x, rot.y, rot.z, rot.w = (float(quaternion.x), float(quaternion.y),
                                          float(quaternion.z), float(quaternion.w))
            velocity.angular.x, velocity.angular.y, velocity.angular.z = (float(v) for v in w)
            acceleration.angular.x, acceleration.angular.y, acceleration.angular.z = (float(v) for v in dw)
        point = MultiDOFJointTrajectoryPoint()
        point.transforms = [transform]
        point.velocities = [velocity]
        point.accelerations = [acceleration]
        point.time_from_start = P.ns_to_duration(t_ns)
        points.append(point)
    msg.points = points
    return msg


def quaternion_matrix(values) -> np.ndarray:
    """R of a unit quaternion given as x, y, z, w (geometry_msgs order)."""
    x, y, z, w = (float(v) for v in values)
    return np.asarray(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix())


def unit_quaternion(value):
    """Check: four finite numbers x, y, z, w of unit norm (within 1e-6)."""
    why = P.length(4, P.finite)(value)
    if why:
        return why
    norm = math.hypot(*(float(v) for v in value))  # no overflow for huge components
    return None if abs(norm - 1.0) <= 1e-6 else f"must be a unit quaternion (x, y, z, w), |q| = {norm:.6g}"


def direction(value):
    """Check: three finite numbers in [-1000, 1000], not all zero."""
    why = P.length(3, P.in_range(-1000.0, 1000.0))(value)
    if why:
        return why
    return None if math.hypot(*(float(v) for v in value)) > 1e-9 else "must not be the zero vector"


class TrajectoryNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        P.declare_use_sim_time(self, True)  # stamps the path on the simulator's clock
        d = P.declare
        d(self, "frame_id", "base_link", "frame the path points are expressed in")
        d(self, "center", [0.45, 0.0], "circle centre in m, each in [-1000, 1000]: (x, y), the "
          "paper's planar circle (z = 0, about +z), or (x, y, z), a circle in the plane of normal")
        d(self, "normal", [0.0, 0.0, 1.0], "3-D circle (center of 3 values): the normal of its "
          "plane (base frame; the turn is counter-clockwise about it unless clockwise)")
        d(self, "zero_direction", [1.0, 0.0, 0.0], "3-D circle: the direction (projected on the "
          "plane) of angle 0 from the centre; start_angle is measured from it about normal")
        d(self, "orientation", [0.0, 0.0, 0.0, 1.0], "R_d at the start, a unit quaternion (x, y, z, "
          "w) in the base frame; fixed all along unless end_orientation is given")
        d(self, "end_orientation", [], "R_d at the end (unit quaternion x, y, z, w): the orientation "
          "is slerped from orientation to it on the path's timing law; empty: fixed")
        d(self, "radius", 0.25, "circle radius in m", floating_point_range=P.float_range(1e-6, 100.0))
        d(self, "duration", 6.0, "s for one turn (quintic rest-to-rest timing)",
          floating_point_range=P.float_range(1e-3, 1e5))
        d(self, "start_angle", math.pi, "angle of the start point about the centre (rad), [-1000, 1000]")
        d(self, "clockwise", False, "direction of the turn: seen from +z (from the tip of normal "
          "for a 3-D circle)")
        d(self, "start_delay", 0.5, "s from a (re)start to the path's start time",
          floating_point_range=P.float_range(0.0, 1e5))
        d(self, "sample_rate", 250.0, "Hz of the points in /idic/reference",
          floating_point_range=P.float_range(1e-3, 1e5))
        d(self, "path", "circle", "what is published: circle (the circle above) | poses "
          "(path_poses); a nav_msgs/Path on ~/path replaces either until path or path_poses "
          "is set again")
        d(self, "path_poses", [], "path: poses: x y z qx qy qz qw per pose (base frame, unit "
          "quaternions, no two consecutive alike), passed through at rest one after the other")
        d(self, "path_max_velocity", [0.2, 0.8], "path of poses: speed limits, translation "
          "(m/s) and rotation (rad/s), each in [1e-6, 100]")
        d(self, "path_max_acceleration", [1.0, 3.0], "path of poses: acceleration limits "
          "(m/s^2, rad/s^2), each in [1e-6, 1e4]")
        d(self, "path_max_jerk", [10.0, 30.0], "path of poses: jerk limits (m/s^3, rad/s^3), "
          "each in [1e-6, 1e6]")
        self._message_poses = None  # the poses of the last ~/path taken, while it is followed
        self.validation = P.ParameterValidation(
            self,
            {
                "frame_id": lambda v: None if v else "must not be empty",
                # bounded: beyond them the path is meaningless (1e300 rad has no phase left)
                "center": lambda v: P.length(2 if len(v) == 2 else 3, P.in_range(-1000.0, 1000.0))(v),
                "normal": direction,
                "zero_direction": direction,
                "orientation": unit_quaternion,
                "end_orientation": lambda v: None if len(v) == 0 else unit_quaternion(v),
                "radius": P.positive,
                "duration": P.positive,
                "start_angle": P.in_range(-1000.0, 1000.0),
                "start_delay": P.non_negative,
                "sample_rate": P.positive,
                "path": P.one_of(("circle", "poses")),
                "path_poses": _flat_poses,
                "path_max_velocity": lambda v: check_limit_pair("velocity", v),
                "path_max_acceleration": lambda v: check_limit_pair("acceleration", v),
                "path_max_jerk": lambda v: check_limit_pair("jerk", v),
            },
            cross_check=self._cross_check,
            on_applied=self._on_applied,
        )
        self.validation.validate_current()
        why = self._cross_check(self.validation.current_values())
        if why:
            raise P.StartupError(why)
        P.report_unknown_overrides(self)
        self.path, self.orientation = self._path()
        self.start_ns = None  # path start time, None until the first (re)start
        self.publisher = self.create_publisher(MultiDOFJointTrajectory, "/idic/reference", REFERENCE_QOS)
        self.service = self.create_service(Trigger, "/trajectory/start", self._on_start)
        self.path_sub = self.create_subscription(Path, "~/path", self._on_path, PATH_QOS)
        self._clock_sub = None
        if self.get_parameter("use_sim_time").value:
            # TimeSource updates the clock from /clock too; this one only notices the first message
            self._clock_sub = self.create_subscription(
                Clock, "/clock", self._on_first_clock, QoSProfile(depth=1)
            )
            self.get_logger().info("waiting for /clock (use_sim_time) before the first start")
        else:
            self.restart(self.get_clock().now().nanoseconds)

    # ------------------------------------------------------------------ path

    def _cross_check(self, values):
        if values["path"] == "poses" and not len(values["path_poses"]):
            return "path: poses needs path_poses (x y z qx qy qz qw per pose)"
        # the path of poses of the parameters and a ~/path being followed, with these values
        for name, poses in (("path_poses", values["path_poses"]), ("~/path", self._message_poses)):
            if poses is None or not len(poses):
                continue
            try:
                path = _pose_path(poses_from_flat(poses) if name == "path_poses" else poses, values)
            except PathError as exc:
                return f"{name}: {exc}"
            count = path.duration * values["sample_rate"]
            if count > MAX_POINTS:
                return (f"{name}: the path takes {path.duration:g} s, {count:g} points at "
                        f"sample_rate exceed {MAX_POINTS}: raise its limits or lower sample_rate")
        if len(values["center"]) == 2 and (list(values["normal"]) != [0.0, 0.0, 1.0]
                                           or list(values["zero_direction"]) != [1.0, 0.0, 0.0]):
            return ("a planar circle (center of 2 values) turns about +z from +x: give center 3 "
                    "values (x, y, z) for a circle about normal from zero_direction")
        n, u = np.asarray(values["normal"], dtype=float), np.asarray(values["zero_direction"], dtype=float)
        if np.linalg.norm(np.cross(n, u)) <= 1e-9 * np.linalg.norm(n) * np.linalg.norm(u) + 1e-300:
            return "zero_direction must not be parallel to normal"
        count = values["duration"] * values["sample_rate"]
        if values["path"] == "circle" and count > MAX_POINTS:
            return (
                f"duration * sample_rate = {count:g} points exceeds {MAX_POINTS}; "
                "lower sample_rate"
            )
        return None

    def _path(self):
        """The path, and what gives its orientation (None: the identity, as the planar circle's)."""
        get = lambda name: self.get_parameter(name).value  # noqa: E731
        if self._message_poses is not None or get("path") == "poses":
            poses = self._message_poses
            if poses is None:
                poses = poses_from_flat(get("path_poses"))
            path = _pose_path(poses, {name: get(name) for name in PATH_LIMITS})
            return path, path
        center = tuple(float(c) for c in get("center"))
        direction = -1.0 if get("clockwise") else 1.0
        start = quaternion_matrix(get("orientation"))
        end = quaternion_matrix(get("end_orientation")) if len(get("end_orientation")) else None
        if len(center) == 3:
            path = SpatialCircle(center=center, normal=tuple(get("normal")), radius=get("radius"),
                                 duration=get("duration"), start_angle=get("start_angle"),
                                 direction=direction, zero_direction=tuple(get("zero_direction")),
                                 orientation=start, end_orientation=end)
            return path, path
        path = CirclePath(center=center, radius=get("radius"), duration=get("duration"),
                          start_angle=get("start_angle"), direction=direction)
        if end is None and np.allclose(start, np.eye(3), atol=0.0, rtol=0.0):
            return path, None
        return path, SpatialCircle(center=center + (0.0,), duration=get("duration"),
                                   orientation=start, end_orientation=end)

    def restart(self, now_ns: int):
        """Start the path at now + start_delay and publish it."""
        self.start_ns = now_ns + P.seconds_to_ns(self.get_parameter("start_delay").value)
        self.publish()

    def publish(self):
        msg = trajectory_message(
            self.path,
            self.get_parameter("sample_rate").value,
            self.start_ns,
            self.get_parameter("frame_id").value,
            self.orientation,
        )
        self.publisher.publish(msg)
        x0 = self.path.start
        if isinstance(self.path, PosePath):
            source = "~/path" if self._message_poses is not None else "path_poses"
            self.get_logger().info(
                f"published {len(msg.points)} points: path of {len(self.path.positions)} poses "
                f"({source}), T = {self.path.duration:.6g} s, from "
                f"({', '.join(f'{v:.4f}' for v in x0)}) m, start time {self.start_ns * 1e-9:.6f} s"
            )
            return
        plane = (f", normal {np.round(self.path._n, 6).tolist()}" if isinstance(self.path, SpatialCircle) else "")
        turn = ("" if self.orientation is None else
                ", orientation fixed" if self.orientation.end_orientation is None else ", orientation slerped")
        self.get_logger().info(
            f"published {len(msg.points)} points: circle c = {list(self.path.center)} m{plane}, "
            f"R = {self.path.radius:g} m, T = {self.path.duration:g} s{turn}, from "
            f"({', '.join(f'{v:.4f}' for v in x0)}) m, start time {self.start_ns * 1e-9:.6f} s"
        )

    # ------------------------------------------------------------------ callbacks

    def _on_first_clock(self, msg):
        if self._clock_sub is None:
            return
        self.destroy_subscription(self._clock_sub)
        self._clock_sub = None
        self.restart(P.stamp_to_ns(msg.clock))

    def _on_start(self, request, response):
        if self._clock_sub is not None:
            response.success = False
            response.message = "no /clock received yet (use_sim_time is true)"
            return response
        self.restart(self.get_clock().now().nanoseconds)
        response.success = True
        response.message = f"path starts at {self.start_ns * 1e-9:.6f} s"
        return response

    def _on_path(self, msg):
        """A nav_msgs/Path: followed from now + start_delay if valid, else rejected (logged)."""
        frame = self.get_parameter("frame_id").value
        why = None
        if msg.header.frame_id != frame:
            why = f"its frame_id '{msg.header.frame_id}' is not frame_id '{frame}'"
        else:
            bad = [i for i, pose in enumerate(msg.poses) if pose.header.frame_id not in ("", frame)]
            if bad:
                why = (f"pose {bad[0]} is in frame '{msg.poses[bad[0]].header.frame_id}', not "
                       f"'{frame}'")
        poses = [((p.pose.position.x, p.pose.position.y, p.pose.position.z),
                  (p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z,
                   p.pose.orientation.w)) for p in msg.poses]
        if why is None:
            values = {name: self.get_parameter(name).value for name in PATH_LIMITS}
            try:
                path = _pose_path(poses, values)
            except PathError as exc:
                why = str(exc)
            else:
                count = path.duration * self.get_parameter("sample_rate").value
                if count > MAX_POINTS:
                    why = f"it takes {path.duration:g} s: {count:g} points exceed {MAX_POINTS}"
        if why is not None:
            self.get_logger().warning(f"rejected ~/path: {why}; the published path is unchanged")
            return
        self._message_poses = poses
        self.path, self.orientation = path, path
        self.get_logger().info(f"~/path: {len(poses)} poses taken, T = {path.duration:.6g} s")
        if self._clock_sub is not None:
            self.get_logger().info("~/path: published at the first /clock")
            return
        self.restart(self.get_clock().now().nanoseconds)

    def _on_applied(self, params):
        names = {p.name for p in params}
        if names & {"path", "path_poses"}:
            self._message_poses = None  # the parameters' path again
        if names <= {"use_sim_time", "start_delay"}:
            return
        self.path, self.orientation = self._path()
        self.get_logger().info(
            "parameters set: " + ", ".join(f"{p.name}={p.value!r}" for p in params)
        )
        if self.start_ns is not None:
            self.publish()


def _pose_path(poses, values) -> PosePath:
    """The PosePath of ``poses`` under the path limits in ``values`` (PathError if bad)."""
    return PosePath(poses, *(values[name] for name in PATH_LIMITS))


def _flat_poses(value):
    """Check of path_poses: 7 numbers per pose (the poses themselves: in the cross-check)."""
    try:
        poses_from_flat(value)
    except PathError as exc:
        return str(exc)
    return None


def _ignore_further_sigint():
    """rclpy's SIGINT handler shuts the context down *and* raises KeyboardInterrupt in the main
    thread; when the signal lands on a DDS thread the shutdown can be seen first and the
    pending KeyboardInterrupt would then fire inside destroy_node.  Ignoring SIGINT from here
    on drops it (SIGTERM and SIGKILL still work)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def main(args=None) -> int:
    try:
        rclpy.init(args=args)
    except Exception as exc:
        print(f"{NODE_NAME}: error: {P._first_line(exc)}", file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        node = TrajectoryNode()
        executor = make_executor()
        executor.add_node(node)
        # With use_sim_time the node's TimeSource takes every /clock message (250 per second of
        # sim time): with the EventsExecutor that costs a fraction of SingleThreadedExecutor's
        # Python round trip.  Not spin(): the 7.1.6 EventsExecutor.spin() busy-waits; waiting on
        # a future that never completes, with a timeout, idles and returns to check rclpy.ok().
        never = Future()
        while rclpy.ok():
            executor.spin_until_future_complete(never, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        _ignore_further_sigint()
    except (P.StartupError, ValueError) as exc:
        print(f"{NODE_NAME}: error: {P._first_line(exc)}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
