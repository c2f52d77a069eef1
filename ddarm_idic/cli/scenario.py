"""`scenario`: the paper's closed-loop scenario with the ROS-free core (no nodes, no DDS).

``scenario`` runs the paper's planar arm; ``scenario --arm panda --task pose|position`` runs
the Panda analogue (:func:`ddarm_idic.core.scenario.panda_scenario`).  Prints the figures
of merit and, with ``--out DIR``, writes them to ``DIR/metrics_core.json`` and a Fig. 3-style
figure of the run to ``DIR/fig3_core.png``.

Metrics besides the paper's (all over the controller ticks unless said otherwise):

* ``n``, ``m``, ``r``; ``pre_contact_max_position_error_mm``,
  ``pre_contact_max_orientation_error_mrad`` (null for a task without orientation rows):
  max |x_d - x| and |log(R_d R^T)| before the first contact (of any integration step);
* ``contact_mean_force_N``: mean |f| over the ticks in contact;
  ``contact_mean_force_predicted_N``: the mean over the same ticks of the K_d prediction
  f* = (K_nn delta_d + B_nn v_d,n + Lambda_nn a_d,n) / (alpha + K_nn / K_e), the normal row of
  the closed loop Lambda (x_d'' - x'') + B_d e' + K_d e = alpha f (eqs. 20, 28) with the end
  effector held on the surface (x_n = surface + f/K_e, x_n' = x_n'' = 0, tangential errors 0):
  delta_d, v_d,n, a_d,n the reference's depth behind the surface and its rates along the
  normal n, K_nn = n^T K_d n, B_nn = n^T B_d n, Lambda_nn = n^T Lambda n at the tick's q;
  ``deepest_point_force_N`` and ``deepest_point_force_predicted_N`` at the tick where
  delta_d is largest (there v_d,n = 0) and the static part alone,
  ``deepest_point_force_static_N`` = K_nn delta_d / (alpha + K_nn / K_e);
  ``contact_settled_*``: the same means without the first 0.1 s of contact (the impact,
  which the quasi-static prediction does not describe);
* ``null_velocity_error_free_median``, ``null_velocity_error_contact_median``,
  ``null_velocity_error_impact_max``: |x_N' - x_Nd'| (Euclidean norm over the r
  coordinates) before contact, in contact, and in the 0.1 s after the first contact;
  ``null_velocity_reference_peak``: max |x_Nd'| for scale;
  with ``--compare-without-contact`` also ``null_velocity_error_contact_median_without_contact``:
  the same median over the same ticks of a second run without the contact, so the two
  medians say what the impact and the contact force did to the null motion.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ddarm_idic.contract import topics as T
from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.decomposition import task_inertia
from ddarm_idic.core.model import ModelError, load_arm_model
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.scenario import ScenarioConfig, panda_scenario, run_scenario
from ddarm_idic.core.terms import robot_terms

ARMS = ("ddarm2", "panda")
TASKS = ("pose", "position")
IMPACT_WINDOW = 0.1  # s after the first contact for null_velocity_error_impact_max


def _contact_normal_in_task(arm, contact) -> np.ndarray | None:
    """The contact normal as an m-vector on the task rows (0 on orientation rows), or None."""
    normal = np.zeros(arm.m)
    if isinstance(contact, Wall):
        normal[: len(contact.normal)] = contact.normal  # the wall's coordinates are the task's
        return normal
    if isinstance(contact, ContactPlane):
        for a, axis in enumerate(arm.task_axes):
            if axis < 3:
                normal[a] = contact.normal[axis]
        return normal
    return None


def _reference_depth(arm, config, t) -> tuple:
    """(delta_d, v_d,n, a_d,n): the reference's depth behind the contact surface and its rates."""
    contact = config.wall
    if isinstance(contact, Wall):
        x, dx, ddx = config.path.sample(t)
        n = np.asarray(contact.normal, dtype=float)
        k = len(n)
        return float(n @ x[:k]) - contact.position, float(n @ dx[:k]), float(n @ ddx[:k])
    p, v, a = config.path.sample(t)
    n = np.asarray(contact.normal, dtype=float)
    return contact.signed_distance(p), float(n @ v), float(n @ a)


def predicted_contact_forces(arm, config, result, ticks) -> np.ndarray:
    """f* of the module docstring at the given tick indices."""
    gains = config.gains
    normal = _contact_normal_in_task(arm, config.wall)
    K_nn = float(normal @ gains.Kd @ normal)
    B_nn = float(normal @ gains.Bd @ normal)
    out = np.empty(len(ticks))
    for i, k in enumerate(ticks):
        terms = robot_terms(arm, result.q[k], result.dq[k])
        Lambda_nn = float(normal @ task_inertia(terms.J, terms.H) @ normal)
        depth, v_n, a_n = _reference_depth(arm, config, result.t[k])
        f = ((K_nn * depth + B_nn * v_n + Lambda_nn * a_n)
             / (gains.alpha + K_nn / config.wall.stiffness))
        out[i] = max(f, 0.0)
    return out


def scenario_metrics(result, arm=None, config: ScenarioConfig | None = None) -> dict:
    contact = result.contact_mask()
    null_error = np.abs(result.dx_N - result.dx_Nd).max(axis=1)
    metrics = {
        "sim_duration_s": float(result.t[-1] + (result.t[1] - result.t[0])),
        "wall_time_s": result.wall_time,
        "max_free_motion_error_m": result.max_free_motion_error(),
        "first_contact_time_s": result.first_contact_time(),
        "peak_contact_force_N": result.peak_contact_force(),
        "mean_contact_force_N": float(np.linalg.norm(result.f[contact], axis=1).mean())
        if contact.any()
        else 0.0,
        "max_null_velocity_error": float(null_error.max()),
        "manipulability_range": [float(result.manipulability.min()),
                                 float(result.manipulability.max())],
        "peak_torque_Nm": np.abs(result.tau).max(axis=0).tolist(),
    }
    if arm is None or config is None:
        return metrics
    first = result.first_contact_time()
    free = result.t < first
    null_norm = np.linalg.norm(result.dx_N - result.dx_Nd, axis=1)
    impact = (result.t >= first) & (result.t < first + IMPACT_WINDOW)
    metrics.update({
        "arm": arm.model.name,
        "task_axes": [["x", "y", "z", "rx", "ry", "rz"][a] for a in arm.task_axes],
        "n": arm.n, "m": arm.m, "r": arm.r,
        "basis": config.basis, "objective": config.objective,
        "initial_joint_positions": result.q0.tolist() if result.q0 is not None else None,
        "pre_contact_max_position_error_mm": result.max_free_motion_error() * 1e3,
        "pre_contact_max_orientation_error_mrad": result.max_free_motion_orientation_error() * 1e3
        if arm.has_orientation else None,
        "contact_mean_force_N": metrics["mean_contact_force_N"],
        "null_velocity_reference_peak": float(np.linalg.norm(result.dx_Nd, axis=1).max()),
        "null_velocity_error_free_median":
            float(np.median(null_norm[free])) if free.any() else None,
        "null_velocity_error_contact_median":
            float(np.median(null_norm[contact])) if contact.any() else None,
        "null_velocity_error_impact_max": float(null_norm[impact].max()) if impact.any() else None,
    })
    if contact.any() and _contact_normal_in_task(arm, config.wall) is not None:
        ticks = np.flatnonzero(contact)
        predicted = predicted_contact_forces(arm, config, result, ticks)
        depths = np.array([_reference_depth(arm, config, result.t[k])[0] for k in ticks])
        deepest = int(np.argmax(depths))
        normal = _contact_normal_in_task(arm, config.wall)
        K_nn = float(normal @ config.gains.Kd @ normal)
        settled = result.t[ticks] >= first + IMPACT_WINDOW
        metrics.update({
            "contact_mean_force_predicted_N": float(predicted.mean()),
            "contact_settled_mean_force_N":
                float(np.linalg.norm(result.f[ticks[settled]], axis=1).mean())
                if settled.any() else None,
            "contact_settled_mean_force_predicted_N":
                float(predicted[settled].mean()) if settled.any() else None,
            "deepest_point_time_s": float(result.t[ticks[deepest]]),
            "deepest_point_force_N": float(np.linalg.norm(result.f[ticks[deepest]])),
            "deepest_point_force_predicted_N": float(predicted[deepest]),
            "deepest_point_force_static_N": float(
                K_nn * depths[deepest] / (config.gains.alpha + K_nn / config.wall.stiffness)
            ),
        })
    return metrics


def write_core_figure(result, arm, config, path: Path, title: str = "") -> Path:
    """Fig. 3-style sheet of a core run: panels (a)-(e) of :mod:`ddarm_idic.analysis.figures`
    (position rows only in (a), (b)), (f) the normal contact force, and for a pose task an
    orientation-error panel."""
    from ddarm_idic.analysis import figures

    plt = figures.plt
    mp = len(arm.position_axes)
    contact = np.flatnonzero(np.linalg.norm(result.f_sim, axis=1) > 0.0)
    normal = _contact_normal_in_task(arm, config.wall)
    sig = SimpleNamespace(
        t=result.t, x=result.x, x_d=result.x_d, dx=result.dx[:, :mp], dx_d=result.dx_d[:, :mp],
        task_axes=arm.position_axes, dx_N=result.dx_N, dx_Nd=result.dx_Nd,
        manipulability=result.manipulability, tau=result.tau, tau_t=result.t,
        tau_source=T.COMMANDS.name, joint_names=list(arm.joint_names),
        wrench_t=np.empty(0),
        contact_start=float(result.t_sim[contact[0]]) if contact.size else None,
        contact_end=float(result.t_sim[contact[-1]]) if contact.size else None,
    )
    rows = 4 if arm.has_orientation else 3
    fig, axes = plt.subplots(rows, 2, figsize=(13, 3.7 * rows), constrained_layout=True)
    axes = axes.ravel()
    for ax, (key, _, label) in zip(axes, figures.PANELS[:5]):
        figures.draw_panel(ax, key, sig)
        ax.set_title(f"({key}) {label}", loc="left", fontsize=11)
    if config.basis == "weighted":  # V^T H V = I: x_N' = V^T H q' is in sqrt(kg) m/s
        axes[2].set_ylabel("null velocity (V$^T$HV = I)")
    ax = axes[5]
    figures._shade(ax, sig)
    if normal is not None:
        f_normal = result.f_sim @ normal
        tt, ff = figures._thin(result.t_sim, f_normal)
        ax.plot(tt, ff, color=figures.COLORS[3], lw=1.0, label="f along the contact normal")
    figures._finish(ax, "force (N)")
    ax.set_xlim(result.t[0], result.t[-1])
    ax.set_title("(f) Normal contact force", loc="left", fontsize=11)
    if arm.has_orientation:
        ax = axes[6]
        figures._shade(ax, sig)
        ax.plot(result.t, result.orientation_error * 1e3, color=figures.COLORS[0], lw=1.2,
                label="|log(R_d R$^T$)|")
        figures._finish(ax, "orientation error (mrad)")
        ax.set_title("(g) Orientation error", loc="left", fontsize=11)
        ax = axes[7]
        figures._shade(ax, sig)
        ax.semilogy(result.t, np.maximum(result.error * 1e3, 1e-9), color=figures.COLORS[1], lw=1.2,
                    label="|p_d - p|")
        figures._finish(ax, "position error (mm)")
        ax.set_title("(h) Position error", loc="left", fontsize=11)
    if title:
        fig.suptitle(title, fontsize=12)
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def build(args):
    """(arm, config) for the command line ``args``."""
    if args.arm == "panda":
        from ddarm_idic.core.robots import load_named_arm

        arm = load_named_arm("panda", args.task or "pose")
        config = panda_scenario(arm, objective=args.objective or "manipulability")
    else:
        if args.task not in (None, "planar"):
            raise ModelError("the planar arm has the paper's task only (omit --task)")
        arm = load_arm_model(args.urdf)
        config = ScenarioConfig()
        if args.objective:
            config.objective = args.objective
    config.duration = args.duration
    config.integrator = args.integrator
    return arm, config


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="ddarm2", choices=ARMS,
                        help="ddarm2: the paper's planar arm (default); "
                             "panda: Franka Panda, 7 joints")
    parser.add_argument("--task", default=None, choices=TASKS,
                        help="Panda task: pose (m = 6, default) or position (m = 3)")
    parser.add_argument("--objective", default=None, choices=OBJECTIVES,
                        help="secondary objective of the null motion (default manipulability)")
    parser.add_argument("--urdf", default=None,
                        help="URDF of the planar arm (default: config/ddarm2.urdf)")
    parser.add_argument("--duration", type=float, default=6.0, help="simulated seconds")
    parser.add_argument(
        "--integrator", default="semi_implicit_euler", choices=["semi_implicit_euler", "rk4"]
    )
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for metrics_core.json and fig3_core.png")
    parser.add_argument("--compare-without-contact", action="store_true",
                        help="run again without the contact and compare the null velocity error")
    args = parser.parse_args(argv)
    try:
        arm, config = build(args)
    except ModelError as exc:
        print(f"scenario: {exc}", file=sys.stderr)
        return 2
    result = run_scenario(arm, config)
    metrics = scenario_metrics(result, arm, config)
    if args.compare_without_contact and result.contact_mask().any():
        free_config = dataclasses.replace(config, wall=None)
        free = run_scenario(arm, free_config)
        contact = result.contact_mask()
        metrics["null_velocity_error_contact_median_without_contact"] = float(
            np.median(np.linalg.norm(free.dx_N - free.dx_Nd, axis=1)[contact])
        )
    name = ("IDIC paper scenario" if args.arm == "ddarm2"
            else f"IDIC Panda scenario, {args.task or 'pose'} task")
    print(f"{name}, ROS-free core (n = {arm.n}, m = {arm.m}, r = {arm.r})")
    print(f"  max free-motion tracking error : {metrics['max_free_motion_error_m'] * 1e3:.4f} mm")
    if metrics["pre_contact_max_orientation_error_mrad"] is not None:
        print("  max free-motion orientation err: "
              f"{metrics['pre_contact_max_orientation_error_mrad']:.4f} mrad")
    print(f"  peak contact force             : {metrics['peak_contact_force_N']:.1f} N")
    print(f"  mean contact force in contact  : {metrics['mean_contact_force_N']:.1f} N"
          + (f" (K_d-predicted {metrics['contact_mean_force_predicted_N']:.1f} N)"
             if "contact_mean_force_predicted_N" in metrics else ""))
    if "deepest_point_force_N" in metrics:
        print(f"  force at the deepest point     : {metrics['deepest_point_force_N']:.2f} N "
              f"(predicted {metrics['deepest_point_force_predicted_N']:.2f} N, "
              f"static {metrics['deepest_point_force_static_N']:.2f} N)")
    if metrics["null_velocity_error_contact_median"] is not None:
        print("  null velocity error, median    : "
              f"{metrics['null_velocity_error_free_median']:.3g} free, "
              f"{metrics['null_velocity_error_contact_median']:.3g} in contact, "
              f"max {metrics['null_velocity_error_impact_max']:.3g} in the {IMPACT_WINDOW} s "
              "after impact"
              + (f"; {metrics['null_velocity_error_contact_median_without_contact']:.3g} "
                 "over the same ticks without contact"
                 if "null_velocity_error_contact_median_without_contact" in metrics else ""))
    if metrics.get("contact_settled_mean_force_N") is not None:
        print(f"  mean force after the impact    : {metrics['contact_settled_mean_force_N']:.2f} N "
              f"(K_d-predicted {metrics['contact_settled_mean_force_predicted_N']:.2f} N)")
    print(f"  wall time                      : {metrics['wall_time_s']:.2f} s "
          f"for {metrics['sim_duration_s']:.2f} s simulated")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "metrics_core.json").write_text(json.dumps(metrics, indent=2))
        print(f"  metrics written to             : {args.out / 'metrics_core.json'}")
        figure = write_core_figure(result, arm, config, args.out / "fig3_core.png", title=name)
        print(f"  figure written to              : {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
