"""The default integrator (semi-implicit Euler, 25 kHz) agrees with RK4 where it matters.

Justifies the choice documented in ddarm_idic/core/simulation.py:
* closed loop, first 0.5 s of the paper scenario: the semi-implicit Euler state
  differs from RK4 by a small fraction of the controller's own tracking error,
  and the difference halves when dt halves (it is the first-order truncation of
  the Euler scheme, RK4 being the accurate reference);
* the stiff part, a bounce on the 200 kN/m wall (simulator alone, zero torque,
  0.3 m/s into the wall): same peak force, same contact duration and rebound
  velocity as RK4, and the energy 1/2 q'^T H q' + 1/2 K_e d^2 after the bounce is
  the energy before (the scheme neither adds nor removes energy from the spring);
  inside the contact it oscillates by O(dt), halving with dt.
"""

import numpy as np
import pytest

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.decomposition import weighted_pseudoinverse
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import end_effector_position, jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.core.simulation import ArmSimulator

ARM = load_arm_model()
WINDOW = 0.5  # s


@pytest.fixture(scope="module")
def runs():
    return {
        "euler": run_scenario(ARM, ScenarioConfig(duration=WINDOW)),
        "euler_half_dt": run_scenario(ARM, ScenarioConfig(duration=WINDOW, substeps=200)),
        "rk4": run_scenario(ARM, ScenarioConfig(duration=WINDOW, integrator="rk4")),
    }


def test_closed_loop_window_agrees_with_rk4(runs):
    euler, half, rk4 = runs["euler"], runs["euler_half_dt"], runs["rk4"]
    tracking = np.abs(rk4.x_d - rk4.x).max()
    assert tracking > 1e-6  # m: the window has a tracking error to compare with
    diff = np.abs(euler.x - rk4.x).max()
    assert diff < 0.1 * tracking, f"|x_euler - x_rk4| = {diff:.2e} m vs tracking error {tracking:.2e} m"
    assert np.abs(euler.q - rk4.q).max() < 1e-5  # rad
    assert np.abs(euler.tau - rk4.tau).max() < 1e-3 * np.abs(rk4.tau).max()
    # first order: halving dt halves the difference to RK4
    ratio = np.abs(half.x - rk4.x).max() / diff
    assert 0.4 < ratio < 0.6, f"difference ratio at dt/2: {ratio:.3f}"


def bounce(integrator, dt, duration=0.08):
    """Zero-torque arm sent at 0.3 m/s (W = H particular solution) into the wall 1 cm away."""
    wall = Wall()
    q = np.array([-0.5, 1.0, 0.8])
    for _ in range(50):
        q = q + np.linalg.pinv(jacobian(ARM, q)) @ (np.array([0.64, 0.0]) - end_effector_position(ARM, q))
    dq = weighted_pseudoinverse(jacobian(ARM, q), mass_matrix(ARM, q)) @ np.array([0.3, 0.0])
    sim = ArmSimulator(ARM, wall, q, dq, dt=dt, integrator=integrator)
    sim.set_torque(np.zeros(ARM.n))

    def energy():
        return 0.5 * sim.dq @ mass_matrix(ARM, sim.q) @ sim.dq + 0.5 * wall.stiffness * wall.penetration(sim.x) ** 2

    e0 = energy()
    forces, energies = [], []
    for _ in range(int(round(duration / dt))):
        sim.step()
        forces.append(sim.force[0])
        energies.append(energy())
    forces, energies = np.array(forces), np.array(energies) / e0 - 1.0
    touching = np.flatnonzero(forces > 0.0)
    return {
        "peak": forces.max(),
        "contact": (touching[-1] - touching[0] + 1) * dt,
        "rebound": jacobian(ARM, sim.q) @ sim.dq,
        "energy_after": energies[-1],
        "energy_excursion": np.abs(energies).max(),
    }


def test_wall_bounce_agrees_with_rk4_and_keeps_the_energy():
    euler, half, rk4 = bounce("semi_implicit_euler", 4e-5), bounce("semi_implicit_euler", 2e-5), bounce("rk4", 4e-5)
    assert rk4["peak"] > 100.0  # N: a real impact
    assert rk4["rebound"][0] < -0.29  # elastic: comes back at ~0.3 m/s
    assert abs(euler["peak"] - rk4["peak"]) < 1e-3 * rk4["peak"]
    assert abs(euler["contact"] - rk4["contact"]) <= 2 * 4e-5
    np.testing.assert_allclose(euler["rebound"], rk4["rebound"], atol=1e-4)
    assert abs(rk4["energy_after"]) < 1e-5
    assert abs(euler["energy_after"]) < 1e-4
    assert euler["energy_excursion"] < 0.01
    assert 0.4 < half["energy_excursion"] / euler["energy_excursion"] < 0.6
