"""Singular band (docs/equations.md, "Singular and unreachable poses") on the paper's planar arm:
it tracks the paper's circle in free space while the target leaves for (1.2, 0) m (the arm
reaches 0.9 m: through its elbow-straight pose) over 2 s, stays 1 s and comes back over 2 s.
With singular_threshold 0.2 m: every command finite, no torque at its limit (before the clip), no
command step above 10 N m, within 0.5 mm of the circle from 1 s after the target is back, the
arm kept off the exact singularity.  Without the band the commands saturate and jump."""

import numpy as np

from robust_cases import SINGULAR_THRESHOLD, Excursion
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.core.trajectory import CirclePath

FAR = np.array([1.2, 0.0, 0.0])


def stretched(threshold):
    arm = load_arm_model()
    path = Excursion(CirclePath(), FAR)
    config = ScenarioConfig(path=path, wall=None, singular_threshold=threshold,
                            duration=path.returned + 1.5)
    return arm, path, run_scenario(arm, config)


def test_planar_arm_through_its_elbow_straight_pose_and_back():
    arm, path, run = stretched(SINGULAR_THRESHOLD)
    limits = arm.effort_limits
    assert np.isfinite(run.tau).all()
    assert (np.abs(run.tau) < limits).all(), (np.abs(run.tau) / limits).max()
    steps = np.abs(np.diff(run.tau, axis=0)).max()
    assert steps <= 10.0, steps
    sigma = np.array([np.linalg.svd(jacobian(arm, q), compute_uv=False).min() for q in run.q])
    assert 0.02 < sigma.min() < SINGULAR_THRESHOLD
    assert np.linalg.norm(run.x, axis=1).max() > 0.88  # stretched out (full reach 0.9 m)
    circle = np.array([path.base.sample(t)[0] for t in run.t])
    back = run.t >= path.returned + 1.0
    worst = np.linalg.norm(run.x[back] - circle[back], axis=1).max()
    assert worst <= 0.5e-3
    print(f"planar: max |tau|/limit {(np.abs(run.tau) / limits).max():.2f}, max step {steps:.2f} "
          f"N m, sigma_min {sigma.min():.4f} m, reach {np.linalg.norm(run.x, axis=1).max():.4f} m, "
          f"back within {worst * 1e3:.4f} mm")


def test_without_the_band_the_stretched_arm_saturates():
    arm, _path, run = stretched(0.0)
    assert (np.abs(run.tau) >= arm.effort_limits - 1e-9).any(axis=1).sum() > 10
    assert np.abs(np.diff(run.tau, axis=0)).max() > 50.0
