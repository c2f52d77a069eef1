"""F/T compensation of the tool's weight, per orientation (docs/equations.md, "A tool with a
payload"): the Panda (pose task, the TCP held in place) tilts its hand by 90 deg about the base x
axis over 3 s in free space, carrying 1.5 kg 5 cm beyond the TCP; the simulated sensor reads the
force that holds and accelerates the tool, m (a_c - g), which turns with the hand in its frame.
With the payload declared and ft_tool_compensation on, the force the ticks use stays <= 0.2 N
(what is left is the tool's own acceleration, m a_c) and the TCP within 0.1 mm; without the
compensation the ticks read the weight, |f| = m g, as a contact force: the hand rises by
(1 - alpha) m g / K_z = 3.27 mm (K e = -(1 - alpha) f at rest with the weight compensated).
Orientation gains K_o = 10 N m/rad, B_o = 0.3 N m s/rad on all three axes (the circle's base-axis
gains damp the hand's own axis, which is no longer z once tilted, too hard for 250 Hz)."""

import numpy as np
import pinocchio as pin

from robust_cases import TOOL, panda_hand_down_6d_optimum, quintic
from runtime_closed_loop import make_runtime, run
from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.simulation import ArmSimulator
from ddarm_idic.runtime.pose_reference import PoseReference, SampledRotation

T = 3.0
AXIS = np.array([1.0, 0.0, 0.0])


def tilting(p0, R0):
    times = np.arange(0.0, T + 1e-9, 0.004)
    s = np.array([quintic(t / T) for t in times]) * np.array([1.0, 1.0 / T, 1.0 / T ** 2])
    angle = 0.5 * np.pi * s
    rotations = np.array([pin.exp3(a * AXIS) @ R0 for a in angle[:, 0]])
    still = np.zeros((len(times), 3))
    position = SampledReference(times, np.tile(p0, (len(times), 1)), still, still)
    rotation = SampledRotation(times, rotations, angle[:, 1:2] * AXIS, angle[:, 2:3] * AXIS)
    return PoseReference(position, rotation, 6)


def tilt(compensate: bool):
    arm = load_named_arm("panda", "pose")
    q0 = np.array(panda_hand_down_6d_optimum())
    p0, R0 = end_effector_pose(arm, q0)
    sim = ArmSimulator(load_named_arm("panda", "pose"), None, q0, dt=4e-5, payload=TOOL)
    runtime = make_runtime(arm, null_basis="weighted", Bd=[60.0] * 3 + [0.3] * 3,
                           Kd=[900.0] * 3 + [10.0] * 3, payload_mass=TOOL.mass,
                           payload_com=list(TOOL.com), payload_inertia=list(TOOL.inertia),
                           ft_tool_compensation=compensate)
    rec = run(runtime, sim, T + 1.5, tilting(p0, R0), start_ns=500_000_000,
              wrench_frame="panda_hand_tcp")
    turned = np.degrees(np.linalg.norm(pin.log3(end_effector_pose(arm, rec.q[-1])[1] @ R0.T)))
    return rec, np.linalg.norm(rec.force[:, :3], axis=1), np.linalg.norm(rec.x - p0, axis=1), turned


def test_compensated_wrench_stays_small_while_the_hand_tilts():
    rec, force, drift, turned = tilt(compensate=True)
    assert abs(turned - 90.0) < 0.1
    assert force.max() <= 0.2, force.max()
    assert drift.max() <= 0.1e-3
    print(f"compensated: max |f| {force.max():.4f} N while tilting 90 deg, TCP within "
          f"{drift.max() * 1e3:.4f} mm")


def test_uncompensated_the_ticks_read_the_weight():
    rec, force, drift, _ = tilt(compensate=False)
    weight = TOOL.mass * 9.81
    assert abs(force[-1] - weight) < 0.05
    rise = (1.0 - 0.8) * weight / 900.0
    assert abs(drift[-1] - rise) <= 0.03 * rise, (drift[-1], rise)
    print(f"uncompensated: |f| {force[-1]:.4f} N (m g = {weight:.4f}), the hand "
          f"{drift[-1] * 1e3:.4f} mm off ((1 - alpha) m g / K = {rise * 1e3:.4f})")
