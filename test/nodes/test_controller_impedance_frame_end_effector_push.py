"""impedance_frame: end_effector on the Panda (config/panda.yaml, pose task) with the hand turned
0.9 rad about z and tilted 0.4 rad: the lockstep simulator's contact plane, its normal n along no
axis of the base or the hand, pushes back a target 8 mm behind it.  Frictionless, the plane pushes
only along n, so at rest the arm's deflection is e = alpha K⁻¹ f with the stiffness it shows in
the base frame: with K_ee = diag(300, 900, 2700) N/m on the hand's axes that is R K_ee Rᵀ (within
2 % of |e|), e leaves n (by more than 20 degrees: n is R (1, 1, 1) / √3), and K_ee taken as
base-frame gains would predict an e more than 25 % off.  The orientation error stays below 1 mrad (no moment at the tool centre
point)."""

import numpy as np
import pinocchio as pin
from geometry_msgs.msg import Transform, Twist, Vector3Stamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from conftest import REPO, wait_until
from rclpy_peer import RosPeer

RECORD_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
PANDA = REPO / "config" / "panda.yaml"
ALPHA = 0.8
K_EE = np.array([300.0, 900.0, 2700.0])
P0 = np.array([0.45, 0.0, 0.45])
R0 = pin.exp3(np.array([0.0, 0.0, 0.9])) @ pin.exp3(np.array([0.0, 0.4, 0.0])) @ pin.exp3(
    np.array([np.pi, 0.0, 0.0]))  # the hand down, tilted 0.4 rad about y, turned 0.9 rad about z
N = R0 @ np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)  # equally along the three hand axes
GAP, DEPTH = 0.002, 0.008  # the plane 2 mm from the start point, the target 8 mm past it
SETTLED = (2.0, 2.5)  # s of sim time: the window averaged


def stamp(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def listed(values):
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def target_message(position, rotation):
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = "panda_link0"
    msg.joint_names = ["panda_hand_tcp"]
    point = MultiDOFJointTrajectoryPoint()
    tr = Transform()
    tr.translation.x, tr.translation.y, tr.translation.z = (float(v) for v in position)
    quat = pin.Quaternion(rotation)
    tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w = quat.x, quat.y, quat.z, quat.w
    point.transforms, point.velocities, point.accelerations = [tr], [Twist()], [Twist()]
    msg.points.append(point)
    return msg


def test_end_effector_gains_seen_rotated_in_a_push(nodes, ros_env):
    quat = pin.Quaternion(R0)
    with RosPeer(ros_env) as peer:
        errors, turns, forces = [], [], []
        node = peer.node
        vector = lambda m: (stamp(m), np.array([m.vector.x, m.vector.y, m.vector.z]))  # noqa: E731
        node.create_subscription(Vector3Stamped, "/idic/task_error",
                                 lambda m: errors.append(vector(m)), RECORD_QOS)
        node.create_subscription(Vector3Stamped, "/idic/orientation_error",
                                 lambda m: turns.append(vector(m)), RECORD_QOS)
        node.create_subscription(WrenchStamped, "/idic/contact_force", lambda m: forces.append(
            (stamp(m), np.array([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z]))),
            RECORD_QOS)
        reference = node.create_publisher(MultiDOFJointTrajectory, "/idic/reference", RECORD_QOS)
        reference.publish(target_message(P0 + (GAP + DEPTH) * N, R0))
        sim = nodes.start(
            "simulator", "-p", f"initial_ee_position:={listed(P0)}",
            "-p", f"initial_ee_orientation:={listed([quat.x, quat.y, quat.z, quat.w])}",
            "-p", f"wall_point:={listed(P0 + GAP * N)}", "-p", f"wall_normal:={listed(N)}",
            params_file=PANDA)
        ctl = nodes.start(
            "idic_controller", "-p", "impedance_frame:=end_effector",
            "-p", "wait_for_reference:=true",
            "-p", f"Kd:={listed(list(K_EE) + [30.0, 30.0, 10.0])}", params_file=PANDA)
        assert wait_until(lambda: errors and errors[-1][0] >= SETTLED[1] * 1e9, timeout=600.0), (
            nodes.log_text(sim)[-2000:] + nodes.log_text(ctl)[-2000:])
        assert sim.poll() is None and ctl.poll() is None, nodes.log_text(ctl)

    def mean(series):
        return np.mean([v for s, v in series if SETTLED[0] * 1e9 <= s <= SETTLED[1] * 1e9], axis=0)

    e, f, turn = mean(errors), mean(forces), mean(turns)
    assert f @ N > 2.0 and np.linalg.norm(f - (f @ N) * N) < 1e-6 * np.linalg.norm(f), f  # along n
    K_base = R0 @ np.diag(K_EE) @ R0.T
    predicted = ALPHA * np.linalg.solve(K_base, f)
    naive = ALPHA * np.linalg.solve(np.diag(K_EE), f)
    size = np.linalg.norm(e)
    assert np.linalg.norm(e - predicted) < 0.02 * size, (e, predicted)
    assert np.degrees(np.arccos(e @ N / size)) > 20.0, e
    assert np.linalg.norm(e - naive) > 0.25 * size, (e, naive)
    assert np.linalg.norm(turn) < 1e-3, turn
    mm = lambda v: np.round(v * 1e3, 4).tolist()  # noqa: E731
    print(f"e = {mm(e)} mm, alpha K⁻¹ f: R K Rᵀ {mm(predicted)} mm, K_ee {mm(naive)} mm;"
          f" f = {np.round(f, 3).tolist()} N; |e - prediction| / |e| = "
          f"{np.linalg.norm(e - predicted) / size:.2e}")
