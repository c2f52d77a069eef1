"""Singular band (docs/equations.md, "Singular and unreachable poses"): the Panda (position
task) tracks its circle in free space while the target leaves for a point 1.2 m from the base
(out of reach, 0.19 m beyond the stretched arm) over 2 s, stays there 1 s and comes back over
2 s.  With singular_threshold 0.2 m: every command finite, no torque at its limit (before the
clip), no command step above 10 N m, within 0.5 mm of the circle from 1 s after the target is
back; the arm stays out of the exact singularity (sigma_min > 0.05 m).  Without the band the
same run saturates the joints and its commands jump (the stretched arm flips its elbow)."""

import dataclasses

import numpy as np

from robust_cases import SINGULAR_THRESHOLD, Excursion
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.scenario import panda_scenario, run_scenario

FAR = np.array([np.sqrt(1.2 ** 2 - 0.45 ** 2), 0.0, 0.45])  # 1.2 m from the base, forward


def stretched(threshold):
    arm = load_named_arm("panda", "position")
    config = panda_scenario(arm, wall=False)
    path = Excursion(config.path, FAR)
    config = dataclasses.replace(config, path=path, singular_threshold=threshold,
                                 duration=path.returned + 1.5)
    return arm, config, path, run_scenario(arm, config)


def test_panda_stretched_toward_an_unreachable_target_and_back():
    arm, config, path, run = stretched(SINGULAR_THRESHOLD)
    limits = arm.effort_limits
    assert np.isfinite(run.tau).all()
    assert (np.abs(run.tau) < limits).all(), (np.abs(run.tau) / limits).max()
    steps = np.abs(np.diff(run.tau, axis=0)).max()
    assert steps <= 10.0, steps
    sigma = np.array([np.linalg.svd(jacobian(arm, q), compute_uv=False).min() for q in run.q])
    assert sigma.min() > 0.05 and sigma.min() < SINGULAR_THRESHOLD  # it did go into the band
    reach = np.linalg.norm(run.x, axis=1).max()
    assert reach > 1.0  # stretched out: the circle's points are at most 0.75 m from the base
    circle = np.array([config.path.base.sample(t)[0] for t in run.t])
    back = run.t >= path.returned + 1.0
    assert np.linalg.norm(run.x[back] - circle[back], axis=1).max() <= 0.5e-3
    print(f"panda: max |tau|/limit {(np.abs(run.tau) / limits).max():.2f}, max step {steps:.2f} "
          f"N m, sigma_min {sigma.min():.4f} m, reach {reach:.3f} m, back within "
          f"{np.linalg.norm(run.x[back] - circle[back], axis=1).max() * 1e3:.4f} mm")


def test_without_the_band_the_stretched_arm_saturates():
    arm, _config, _path, run = stretched(0.0)
    assert (np.abs(run.tau) >= arm.effort_limits - 1e-9).any(axis=1).sum() > 10
    assert np.abs(np.diff(run.tau, axis=0)).max() > 50.0
