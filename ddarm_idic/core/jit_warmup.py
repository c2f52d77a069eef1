"""Compile, or load from numba's on-disk cache, the compiled kernels of the controller tick.

``python -m ddarm_idic.core.jit_warmup`` runs a few controller ticks on the default arm
so that numba compiles the kernels once (about 10-15 s on the project's 2-core machine)
and caches them; every later process loads the machine code (about 0.2 s) instead.
Array sizes are not part of a compiled signature: one arm warms the kernels for all arms of
the same kind of task; the general entry (orientation rows, H-orthonormal basis, joint
objectives) is warmed on the Panda when example-robot-data is installed.
Without numba (or with ``DDARM_IDIC_NO_JIT=1``) there is nothing to compile.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from .laws import TaskReference, idic_torque
from .controller import IdicController
from .idic_terms import IdicTerms
from .kinematics import end_effector_pose, end_effector_position
from .model import load_arm_model
from .small_linalg import JIT_ENABLED


def warm_up(urdf_path=None) -> float:
    """Run the compiled paths once (controller tick with and without the secondary task,
    IdicTerms + idic_torque); return the seconds it took."""
    start = time.perf_counter()
    arm = load_arm_model(urdf_path)
    controller = IdicController(arm)
    rng = np.random.default_rng(0)
    q = rng.uniform(-1.0, 1.0, arm.n) + 0.5  # bent, away from the stretched-out singularity
    dq = rng.normal(size=arm.n)
    x = end_effector_position(arm, q)
    reference = TaskReference(x, np.zeros(arm.m), np.zeros(arm.m))
    f = np.zeros(arm.m)
    for secondary in (True, False):
        controller.compute(q, dq, f, reference, secondary_task=secondary)
    ets, x, _, dx_Nd, ddx_Nd = IdicTerms(arm).compute(q, dq, None, controller.gains.kappa)
    idic_torque(ets, x, reference, dx_Nd, ddx_Nd, f, controller.gains)
    _warm_up_panda()
    return time.perf_counter() - start


def _warm_up_panda():
    """The general compiled entry on the Panda (pose and position tasks, every objective)."""
    from .model import ModelError
    from .robots import PANDA_READY, load_named_arm
    from .scenario import panda_gains

    for task in ("pose", "position"):
        try:
            arm = load_named_arm("panda", task)
        except ModelError:  # example-robot-data not installed: nothing to warm
            return
        q = np.array(PANDA_READY)
        p, R = end_effector_pose(arm, q)
        reference = TaskReference(p, np.zeros(arm.m), np.zeros(arm.m),
                                  R if arm.has_orientation else None)
        for objective in ("manipulability", "joint_centre"):
            controller = IdicController(arm, panda_gains(arm.task_axes), basis="weighted",
                                        objective=objective)
            controller.compute(q, np.full(arm.n, 0.1), np.zeros(arm.m), reference)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", default=None,
                        help="URDF of the arm (default: config/ddarm2.urdf)")
    args = parser.parse_args(argv)
    seconds = warm_up(args.urdf)
    state = "compiled or loaded from cache" if JIT_ENABLED else "numba not in use: numpy path"
    print(f"controller kernels {state} in {seconds:.2f} s")


if __name__ == "__main__":
    main()
