"""Initial configuration (section 5): the manipulability optimum on the self-motion at x(0).

Any task and objective: the target is x0 on the position rows and ``rotation`` (R_0) on the
orientation rows (error :func:`.task.task_error`), the gradient that of ``objective``
(:mod:`.objectives`); the defaults are the paper's planar task and manipulability.

The paper integrates (I - J^+ J) grad m(q) = q_h' until q_h' vanishes.  Here
q <- q + s (I - J^+ J) grad m + J^+ (x0 - k(q)) is iterated: the first term is
that flow (explicit Euler with step s), the second a Newton correction that keeps
the end-effector on x0.  It stops when |kappa q_h'| < tolerance (so the null
velocity reference kappa Lambda_N^-1 V^T grad m starts at rest) and x is on x0.
The default tolerance, 1e-7, is ten times below the 1e-6 of the issue so that
x_Nd' = kappa Lambda_N^-1 V^T grad m (Lambda_N ~ 0.5 here) is below 1e-6 as well.
"""

from __future__ import annotations

import numpy as np

from .kinematics import (
    end_effector_pose,
    end_effector_position,
    jacobian,
    jacobian_partial_derivatives,
)
from .model import ArmModel
from .objectives import objective_gradient
from .objectives.manipulability import manipulability_gradient_from
from .task import task_error

#: Seed of the iteration: an elbow configuration that reaches (0.2, 0) with the
#: links folded back, converging to the optimum drawn in the paper's Fig. 2
#: (link 1 up from the base, end-effector below it).
DEFAULT_SEED = (1.2, -2.0, -1.6)


class InitialConfigurationError(RuntimeError):
    """The iteration did not converge (unreachable x0 or a singular seed)."""


def homogeneous_velocity(J: np.ndarray, grad_m: np.ndarray) -> np.ndarray:
    """q_h' = (I - J^+ J) grad m (the paper's optimality condition)."""
    J_pinv = np.linalg.pinv(J)
    return grad_m - J_pinv @ (J @ grad_m)


def initial_configuration(
    arm: ArmModel,
    x0=(0.2, 0.0),
    seed=DEFAULT_SEED,
    kappa: float = 100.0,
    tolerance: float = 1e-7,
    step: float = 2.0,
    max_iterations: int = 20000,
    rotation=None,
    objective: str = "manipulability",
) -> np.ndarray:
    """q(0) with k(q) = x0 (and R(q) = ``rotation`` for orientation rows) and
    |kappa (I - J^+ J) grad p(q)| < tolerance, p the ``objective``."""
    x0 = np.asarray(x0, dtype=float)
    q = np.array(seed, dtype=float)
    if q.shape != (arm.n,):
        raise InitialConfigurationError(f"seed must have {arm.n} joints, got {q.shape}")
    if arm.has_orientation and rotation is None:
        raise InitialConfigurationError("the task has orientation rows: give the initial rotation")
    axes = np.ascontiguousarray(arm.task_axes, dtype=np.int64)
    R0 = np.eye(3) if rotation is None else np.ascontiguousarray(rotation, dtype=float)
    for _ in range(max_iterations):
        J = jacobian(arm, q)
        if objective == "manipulability":
            grad_m = manipulability_gradient_from(J, jacobian_partial_derivatives(arm, q))
        else:
            grad_m = objective_gradient(objective, arm, q)
        q_h = homogeneous_velocity(J, grad_m)
        if arm.has_orientation:
            p, R = end_effector_pose(arm, q)
            error = task_error(axes, p, R, x0, R0)
        else:
            error = x0 - end_effector_position(arm, q)
        if kappa * np.linalg.norm(q_h) < tolerance and np.linalg.norm(error) < 1e-12:
            return q
        q = q + step * q_h + np.linalg.pinv(J) @ error
    raise InitialConfigurationError(
        f"no converged initial configuration for x0={x0.tolist()} from seed {list(seed)} "
        f"after {max_iterations} iterations (|kappa q_h'| = {kappa * np.linalg.norm(q_h):.3g}, "
        f"|task error| = {np.linalg.norm(error):.3g})"
    )
