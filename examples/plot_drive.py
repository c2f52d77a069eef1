"""Plot a driven run from its bag: the end-effector path with the reference the controller
tracked (x_d = x(q) + e, from /joint_states and /idic/task_error) and the contact force.

    python3 examples/plot_drive.py BAG docs/drive_square.png [--arm ddarm2|panda] [--force 20]

The bag needs /joint_states, /idic/task_error and /idic/contact_force (README "Driving the arm").
"""

from __future__ import annotations

import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ddarm_idic.bag.reading import CONTACT_FORCE, TASK_ERROR, read_run  # noqa: E402
from ddarm_idic.core.kinematics import end_effector_pose  # noqa: E402
from ddarm_idic.core.robots import load_named_arm  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("bag")
    p.add_argument("out")
    p.add_argument("--arm", default="ddarm2", choices=("ddarm2", "panda"))
    p.add_argument("--force", type=float, default=None, help="f_d to draw (N)")
    p.add_argument("--wall", type=float, default=0.65, help="the wall's x (m), drawn")
    args = p.parse_args(argv)
    arm = load_named_arm(args.arm, None if args.arm == "ddarm2" else "pose")
    run = read_run(args.bag, list(arm.joint_names), period=1e-5, progress=False)  # every state
    error, force = run.controller[TASK_ERROR], run.controller[CONTACT_FORCE]
    rows = np.searchsorted(run.t, error.t)  # the tick states (their stamps are the ticks')
    rows = np.minimum(rows, len(run.t) - 1)
    ticks = run.t[rows] == error.t
    p_arm = np.array([end_effector_pose(arm, q)[0] for q in run.q[rows[ticks]]])
    p_ref = p_arm + error.values[ticks]
    t = error.t[ticks] * 1e-9

    fig, (path, push) = plt.subplots(1, 2, figsize=(11, 4.2), width_ratios=(1, 1.4))
    path.plot(p_ref[:, 0], p_ref[:, 1], "--", color="tab:orange", lw=2, label="reference x_d")
    path.plot(p_arm[:, 0], p_arm[:, 1], color="tab:blue", lw=1, label="end-effector x")
    path.axvspan(args.wall, args.wall + 0.03, color="0.8", lw=0, label="wall")
    path.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
             title="~/target_pose: a square, then onto the wall")
    path.legend(loc="upper left", fontsize=8)
    ft = force.t * 1e-9
    push.plot(ft, force.values[:, 0], color="tab:red", lw=1.2, label="measured f_x")
    if args.force is not None:
        push.axhline(args.force, color="k", ls=":", lw=1, label=f"f_d = {args.force:g} N")
    speed = np.linalg.norm(np.diff(p_ref, axis=0), axis=1) / np.diff(t)
    twin = push.twinx()
    twin.plot(t[1:], speed, color="tab:orange", lw=1, alpha=0.7, label="|x_d'|")
    twin.set_ylabel("reference speed (m/s)")
    push.set(xlabel="sim time (s)", ylabel="contact force (N)",
             title="~/wrench_reference: press, then let go")
    lines = push.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    push.legend(lines[0] + more[0], lines[1] + more[1], loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}: {len(t)} ticks, {t[-1]:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
