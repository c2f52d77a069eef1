"""Kd stepped 900 -> 3000 N/m at runtime with a 5 mm error, through the lockstep simulator and the
controller: the planar arm pressed against the wall (x = 0.62 m) by a target 5 mm behind it.
With the default gain_ramp_time (0.5 s of sim time) no command changes by more than 10 N m
between ticks (the issue's bound) nor by more than a tenth of what the same change does as a step
(gain_ramp_time 0, set in the same run), and the steady contact force moves from the one of
K_d = 900 to the one of K_d = 3000: f = (K_d d / alpha) / (1 + K_d / (alpha K_e)) within 1 %
(docs/equations.md, desired contact force, f_d = 0).  A change during a ramp (to 900 over 2 s,
then 2000 after 0.5 s) restarts it from the gains in force, without a bump, and ends at the
force of K_d = 2000."""

import numpy as np
from geometry_msgs.msg import Transform, Twist, Vector3Stamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from conftest import wait_until
from rclpy_peer import RosPeer

RECORD_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
WALL, DEPTH, ALPHA, K_E = 0.62, 0.005, 0.8, 200000.0
SOFT, MID, STIFF = ([k, 0.0, 0.0, k] for k in (900.0, 2000.0, 3000.0))


def stamp(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def steady_force(k):
    return (k * DEPTH / ALPHA) / (1.0 + k / (ALPHA * K_E))


def target_message():
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = "base_link"
    msg.joint_names = ["ee"]
    point = MultiDOFJointTrajectoryPoint()
    tr = Transform()
    tr.translation.x, tr.rotation.w = WALL + DEPTH, 1.0
    point.transforms, point.velocities, point.accelerations = [tr], [Twist()], [Twist()]
    msg.points.append(point)
    return msg


def test_kd_step_is_ramped_without_a_bump(nodes, ros_env):
    with RosPeer(ros_env) as peer:
        commands, forces, errors = [], [], []
        node = peer.node
        node.create_subscription(JointState, "/idic/command",
                                 lambda m: commands.append((stamp(m), list(m.effort))), RECORD_QOS)
        node.create_subscription(WrenchStamped, "/idic/contact_force",
                                 lambda m: forces.append((stamp(m), m.wrench.force.x)), RECORD_QOS)
        node.create_subscription(Vector3Stamped, "/idic/task_error",
                                 lambda m: errors.append((stamp(m), m.vector.x)), RECORD_QOS)
        reference = node.create_publisher(MultiDOFJointTrajectory, "/idic/reference", RECORD_QOS)
        reference.publish(target_message())  # latched: x_d 5 mm behind the wall, at rest
        sim = nodes.start("simulator", "-p", "initial_ee_position:=[0.6, 0.0]",
                          "-p", f"wall_position:={WALL}")
        ctl = nodes.start("idic_controller", "-p", "wait_for_reference:=true")

        def sim_time():
            return commands[-1][0] * 1e-9 if commands else 0.0

        def set_at(t, **values):
            """Set the values once sim time passed t; the sim time of the request (the set
            applies at a later tick)."""
            assert wait_until(lambda: sim_time() >= t, timeout=300.0), nodes.log_text(ctl)
            requested = sim_time()
            results = peer.set_parameters("idic_controller", values)
            assert all(r.successful for r in results), [r.reason for r in results]
            return requested

        t_ramp = set_at(1.0, Kd=STIFF)  # the default gain_ramp_time: 0.5 s
        # a change during a ramp: down to 900 over 2 s, then 2000 half a second into it
        t_down = set_at(t_ramp + 1.5, gain_ramp_time=2.0, Kd=SOFT)
        t_mid = set_at(t_down + 0.5, Kd=MID)
        t_back = set_at(t_mid + 3.0, gain_ramp_time=0.0, Kd=SOFT)  # a step back ...
        t_step = set_at(t_back + 1.0, Kd=STIFF)  # ... and the same change as a step
        end = t_step + 1.0
        assert wait_until(lambda: sim_time() >= end, timeout=300.0), nodes.log_text(ctl)
        log = nodes.log_text(ctl)
        assert "applied ['Kd'] (gains ramped over 0.5 s)" in log, log
        restart = "applied ['Kd'] (gains ramped over 2 s, from the gains of the ramp in progress)"
        assert restart in log, log
        assert sim.poll() is None and ctl.poll() is None, nodes.log_text(ctl)

    stamps = np.array([c[0] for c in commands]) * 1e-9
    tau = np.array([c[1] for c in commands])
    assert (np.diff(stamps) > 0).all() and stamps[-1] >= end - 1e-9
    step = np.abs(np.diff(tau, axis=0)).max(axis=1)  # step[i]: tick i -> i + 1
    t_step_end = stamps[1:]

    def window(t0, t1):
        return step[(t_step_end > t0) & (t_step_end <= t1)]

    ramped = window(t_ramp - 0.1, t_down)
    restarted = window(t_down - 0.1, t_back)
    stepped = window(t_step - 0.1, end)
    assert ramped.max() <= 10.0 and restarted.max() <= 10.0, (ramped.max(), restarted.max())
    assert max(ramped.max(), restarted.max()) < 0.1 * stepped.max(), (ramped, restarted, stepped)

    f = dict(forces)
    e = dict(errors)
    settled = [s for s in sorted(f) if 0.8e9 <= s <= t_ramp * 1e9]
    assert settled, "no contact before the change"
    f_soft = np.mean([f[s] for s in settled])
    assert abs(f_soft - steady_force(900.0)) < 0.01 * steady_force(900.0), f_soft
    e_soft = np.mean([e[s] for s in settled if s in e])
    assert 4.9e-3 < e_soft < 5.0e-3, e_soft  # the 5 mm error (less the wall's give)
    def force_before(t):
        return np.mean([f[s] for s in sorted(f) if t - 0.3 <= s * 1e-9 <= t])

    f_stiff, f_mid = force_before(t_down), force_before(t_back)
    assert abs(f_stiff - steady_force(3000.0)) < 0.01 * steady_force(3000.0), f_stiff
    assert abs(f_mid - steady_force(2000.0)) < 0.01 * steady_force(2000.0), f_mid
    print(f"largest command step: ramped {ramped.max():.4f} N m, restarted mid-ramp "
          f"{restarted.max():.4f} N m, stepped {stepped.max():.4f} N m; contact force "
          f"{f_soft:.3f} N (K_d 900) -> {f_stiff:.3f} N (3000) -> {f_mid:.3f} N (2000)")
