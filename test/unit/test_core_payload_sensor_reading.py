"""ArmSimulator with a payload: the plant carries it (the arm given stays as it was), and
sensor_force reads, in the sensor's frame, the force that holds and accelerates the tool,
m (a_c - g): at rest exactly tool_wrench_in_frame's -m g turned into that frame (any frame,
any posture); moving, m a_c with a_c Pinocchio's classical acceleration of a frame put at the
centre of mass (an independent computation of the same point's acceleration).  Without a
payload it is the contact force alone."""

import numpy as np
import pinocchio as pin

from ddarm_idic.core.kinematics import LWA
from ddarm_idic.core.payload import Payload, tool_wrench_in_frame
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.simulation import ArmSimulator

TOOL = Payload(1.5, (0.02, -0.01, 0.05), (0.002, 0.002, 0.001, 0.0, 0.0, 0.0))
Q = np.array([0.3, -0.6, 0.2, -2.0, 0.4, 1.6, -0.5])


def test_at_rest_the_sensor_reads_the_weight_in_its_frame():
    arm = load_named_arm("panda", "position")
    sim = ArmSimulator(arm, None, Q, payload=TOOL)
    assert sim.arm is not arm and arm.model.inertias[7].mass < sim.arm.model.inertias[7].mass
    for frame in ("panda_hand_tcp", "panda_link8", "panda_link5"):
        fid = arm.frame_id(frame)
        force, torque = tool_wrench_in_frame(arm, Q, fid, TOOL)
        np.testing.assert_allclose(sim.sensor_force(fid), force, atol=1e-12)
        R = arm.data.oMf[fid].rotation
        np.testing.assert_allclose(R @ force, [0.0, 0.0, TOOL.mass * 9.81], atol=1e-12)
        assert np.linalg.norm(torque) > 0.0
    assert np.array_equal(ArmSimulator(arm, None, Q).sensor_force(arm.ee_frame_id), np.zeros(3))


def test_moving_the_sensor_reads_mass_times_acceleration_minus_gravity():
    arm = load_named_arm("panda", "position")
    sim = ArmSimulator(arm, None, Q, dq0=np.array([0.5, -0.3, 0.8, 0.4, -1.0, 0.6, 1.2]),
                       payload=TOOL)
    sim.set_torque(np.array([5.0, -20.0, 3.0, 15.0, 1.0, 2.0, 0.5]))
    for _ in range(50):
        sim.step()
    # the centre of mass as a frame of the plant: Pinocchio's classical acceleration there
    model = sim.arm.model.copy()
    ee = model.frames[arm.ee_frame_id]
    placement = ee.placement * pin.SE3(np.eye(3), np.array(TOOL.com))
    fid = model.addFrame(pin.Frame("com", ee.parentJoint, arm.ee_frame_id, placement,
                                   pin.FrameType.OP_FRAME))
    data = model.createData()
    pin.forwardKinematics(model, data, sim.q, sim.dq, sim.ddq)
    pin.updateFramePlacements(model, data)
    a_c = pin.getFrameClassicalAcceleration(model, data, fid, LWA).linear
    expected_base = TOOL.mass * (a_c - model.gravity.linear)
    sensor = arm.frame_id("panda_hand_tcp")
    R = data.oMf[sensor].rotation
    np.testing.assert_allclose(sim.sensor_force(sensor), R.T @ expected_base, atol=1e-9)
    assert np.linalg.norm(a_c) > 1.0  # really moving
