"""Closed loop against the wall with a desired contact force f_d: the measured force settles where
the independent steady-state derivation puts it (docs/equations.md, "Desired contact force").

The planar arm starts at rest 1 cm in front of the paper's wall (x = 0.65 m, K_e = 200 kN/m, a
linear spring), the reference holds still at x_d = (0.65 + d, 0.1) with f_d = (30, 0) N, and the
law runs at 250 Hz on the simulator's 25 kHz integration for 2.5 s.  At rest in contact the
target impedance alpha (f - f_d) = K_d e (eq. 20 with the force reference) and the spring
f = K_e delta, e = d - delta give

    f = (f_d + K_d d / alpha) / (1 + K_d / (alpha K_e)):

29.8322 N with the target on the surface (d = 0: slightly below f_d, the spring yields), 35.4257 N
with the target 5 mm behind it, and 5.5935 N without f_d (d = 5 mm).  The mean over the last
0.5 s must match within 0.02 N: an eighth of the 0.17 N by which the steady force on the surface
differs from f_d itself (so the test tells the derivation from "f = f_d"), and 2.5 times the
largest residual seen (0.008 N, no_null_control, whose self-motion is left free and keeps moving
at ~0.15 rad/s through the 4 ms hold of each torque; the other laws settle within 1e-4 N).
"""

import numpy as np
import pytest

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.initial import initial_configuration
from ddarm_idic.core.laws import LAWS, ImpedanceGains, TaskReference
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

ARM = load_arm_model()
WALL = Wall()  # x = 0.65 m, K_e = 200 kN/m (paper section 5)
GAINS = ImpedanceGains()  # alpha = 0.8, K_d = 900 I (eq. 30)
SURFACE_POINT = np.array([WALL.position, 0.1])
CONTROL_PERIOD, SUBSTEPS, DURATION, AVERAGED = 0.004, 100, 2.5, 0.5
TOLERANCE = 0.02  # N (module docstring)


def steady_force(f_d, behind):
    """The derivation's steady normal force for a target ``behind`` m beyond the surface."""
    alpha, k_d, k_e = GAINS.alpha, GAINS.Kd[0, 0], WALL.stiffness
    return (f_d + k_d * behind / alpha) / (1.0 + k_d / (alpha * k_e))


def settle(law, f_d, behind):
    """(mean normal force over the last AVERAGED s, |x'| at the end)."""
    q0 = initial_configuration(ARM, x0=SURFACE_POINT - [0.01, 0.0])
    sim = ArmSimulator(ARM, WALL, q0, dt=CONTROL_PERIOD / SUBSTEPS)
    controller = IdicController(ARM, GAINS, law=law)
    reference = TaskReference(SURFACE_POINT + [behind, 0.0], np.zeros(2), np.zeros(2),
                              force=np.array([f_d, 0.0]))
    ticks = int(round(DURATION / CONTROL_PERIOD))
    forces = np.empty(ticks)
    for k in range(ticks):
        out = controller.compute(sim.q, sim.dq, sim.force, reference)
        sim.set_torque(out.tau)
        for _ in range(SUBSTEPS):
            sim.step()
        forces[k] = sim.force[0]
    return forces[-int(round(AVERAGED / CONTROL_PERIOD)):].mean(), np.linalg.norm(out.dx)


CASES = [(law, 30.0, 0.0) for law in LAWS] + [(law, 30.0, 0.005) for law in LAWS]
CASES.append(("idic", 0.0, 0.005))


@pytest.mark.parametrize("law, f_d, behind", CASES)
def test_steady_contact_force_matches_the_derivation(law, f_d, behind):
    expected = steady_force(f_d, behind)
    force, speed = settle(law, f_d, behind)
    assert abs(force - expected) < TOLERANCE, (force, expected)
    assert speed < 1e-3  # the end-effector is at rest against the wall
