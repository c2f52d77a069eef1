"""runtime.latency: the horizon is the median measured latency + the command delay, capped, and
not built from stamps on another clock; the predicted state matches an independent integration
of eq. 3 (the package's 25 kHz simulator with the same torque and a wall force) to O(h^3)."""

import numpy as np
import pinocchio as pin

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator
from ddarm_idic.runtime.latency import LatencyEstimator, StatePredictor

MS = 1_000_000


def test_horizon_is_the_median_latency_plus_the_delay_capped():
    est = LatencyEstimator()
    assert est.horizon_ns(500_000, 4 * MS) == 500_000  # nothing measured yet
    for k in range(64):
        est.record(700_000 if k % 8 else 30 * MS)  # one spike in eight is ignored by the median
    assert est.median_ns == 700_000
    assert est.horizon_ns(500_000, 4 * MS) == 1_200_000
    assert est.horizon_ns(5 * MS, 4 * MS) == 4 * MS  # capped at one control period


def test_stamps_on_another_clock_are_not_used():
    est = LatencyEstimator()
    for _ in range(64):
        est.record(-3 * MS)  # stamps ahead of the node clock (sim time with a coarse /clock)
    assert est.clock_mismatch and est.median_ns == 0
    assert est.horizon_ns(500_000, 4 * MS) == 500_000
    for _ in range(64):
        est.record(3600 * 10**9)  # an hour behind: unsynchronised clocks
    assert est.clock_mismatch and est.median_ns == 0
    for _ in range(64):
        est.record(400_000_000)  # a driver whose stamps lag its clock by 0.4 s
    assert est.clock_mismatch and est.median_ns == 0


def test_prediction_matches_an_independent_integration_to_third_order():
    arm = load_arm_model()
    q0 = np.array([1.2, -1.9, -1.3])
    dq0 = np.array([0.4, -0.7, 0.9])
    tau = np.array([20.0, -8.0, 3.0])
    # a measured contact force: what the package's wall model gives at q0
    f0 = Wall(position=0.29, stiffness=2e4).force(ArmSimulator(arm, None, q0).x)
    assert np.abs(f0).max() > 1.0
    errors = []
    for h in (0.5e-3, 1e-3):
        q, dq = rk4_with_held_force(arm, q0, dq0, tau, f0, h)
        qp, dqp = StatePredictor(arm).predict(q0, dq0, tau, f0, h)
        errors.append((np.abs(qp - q).max(), np.abs(dqp - dq).max()))
    # the prediction holds q'' constant: its error is O(h^3) in q and O(h^2) in q'
    assert errors[1][0] < 1e-6, errors
    assert 6.0 < errors[1][0] / errors[0][0] < 10.0, errors
    assert 3.0 < errors[1][1] / errors[0][1] < 5.0, errors
    # without the force term the prediction is clearly worse: the force is used
    qn, _ = StatePredictor(arm).predict(q0, dq0, tau, np.zeros(2), 1e-3)
    q, _ = rk4_with_held_force(arm, q0, dq0, tau, f0, 1e-3)
    assert np.abs(qn - q).max() > 10 * errors[1][0]
    q, dq = StatePredictor(arm).predict(q0, dq0, tau, f0, 0.0)
    assert q is q0 and dq is dq0


def rk4_with_held_force(arm, q0, dq0, tau, f, h, steps=200):
    """RK4 of H q'' = tau - n(q, q') - J(q)^T f (eq. 3) with f held, written out here."""
    model, data = arm.model, arm.model.createData()

    def acc(q, dq):
        return pin.aba(model, data, q, dq, tau - jacobian(arm, q).T @ f)

    q, dq, dt = q0.copy(), dq0.copy(), h / steps
    for _ in range(steps):
        k1q, k1v = dq, acc(q, dq)
        k2q, k2v = dq + 0.5 * dt * k1v, acc(q + 0.5 * dt * k1q, dq + 0.5 * dt * k1v)
        k3q, k3v = dq + 0.5 * dt * k2v, acc(q + 0.5 * dt * k2q, dq + 0.5 * dt * k2v)
        k4q, k4v = dq + dt * k3v, acc(q + dt * k3q, dq + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        dq = dq + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q, dq
