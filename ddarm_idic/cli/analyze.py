"""`analyze BAG --out DIR`: the paper's Fig. 3 and metrics.json from a rosbag2 bag.

Reads any rosbag2 bag (MCAP or sqlite3, from the ``recorder`` or ``ros2 bag record``)
with ``/joint_states`` and ``/idic/reference`` (``/ft_sensor/wrench``,
``/effort_controller/commands`` and the controller state topics are used when present),
recomputes x, x', x_N', x_Nd' and m(q) from the joint states with the URDF through the
core (see :mod:`ddarm_idic.analysis.run_metrics`), and writes to DIR:

* ``fig3.png``: the six panels (a) position, (b) velocity, (c) null-motion velocity,
  (d) manipulability, (e) joint torques, (f) normal contact force;
* ``fig3a_position.png`` ... ``fig3f_contact_force.png``: one file per panel;
* ``metrics.json``: tracking error before/during/after contact, contact forces,
  null-velocity tracking error, manipulability range, torque peaks, duration, counts.

``analyze --compare BAG [BAG ...] --out DIR`` instead draws the comparison sheet of
``compare`` from recorded bags, one run per bag (named by ``--labels`` or the bag's folder
name): ``comparison.png``, ``comparison.json`` and ``comparison.md``
(:mod:`ddarm_idic.cli.compare`), with the same metrics as the core's comparison.

Any arm and task: ``--params-file CONFIG`` (the file the nodes ran with, e.g.
``config/panda.yaml``) takes the arm model (``arm`` / ``urdf_path``, ``ee_frame``, ``task`` /
``task_axes``, ``locked_joints``), ``kappa``, ``objective``, ``null_basis`` and the gains from
its ``idic_controller`` section and the contact (wall or contact plane) from its ``simulator``
section, so that metrics.json also holds the K_d-predicted contact force; options given on the
command line win.  A task with orientation rows adds the orientation error (panel g) and the
position error on a log scale (panel h).

Exit codes: 0 done, 2 bad input (missing bag, topics, URDF, options).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from ddarm_idic.core.decomposition import BASES
from ddarm_idic.core.model import ModelError, load_arm_model
from ddarm_idic.core.objectives import OBJECTIVES
from ddarm_idic.core.robots import ARMS
from ddarm_idic.core.task import NAMED_TASKS
from ddarm_idic.runtime.gain_staging import gain_matrix
from ddarm_idic.analysis.run_metrics import WEIGHTINGS, AnalysisError, metrics, recompute
from ddarm_idic.bag.reading import BagReadError, read_run

#: The defaults of the options that a params file may give instead.
DEFAULTS = {"kappa": 100.0, "ee_frame": "ee_link", "task_axes": "x,y", "normal_axis": "x",
            "objective": "manipulability", "basis": "euclidean"}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="analyze", description=__doc__.splitlines()[0])
    parser.add_argument("bag", type=Path, nargs="?",
                        help="rosbag2 bag folder (or .mcap / .db3 file)")
    parser.add_argument("--compare", type=Path, nargs="+", metavar="BAG",
                        help="compare these bags on one sheet (comparison.png/.json) instead")
    parser.add_argument("--labels", default=None,
                        help="comma-separated names of the --compare bags (default: folder names)")
    parser.add_argument("--out", type=Path, required=True,
                        help="folder for the figures and metrics.json")
    parser.add_argument("--params-file", type=Path, default=None,
                        help="the nodes' parameter file: arm model, kappa, objective, null basis, "
                             "gains and contact from it (command-line options win)")
    parser.add_argument("--kappa", type=float, default=None,
                        help="null-motion gain of x_Nd' = kappa Lambda_N^-1 V^T grad p "
                             "(default 100)")
    parser.add_argument("--objective", default=None, choices=OBJECTIVES,
                        help="secondary objective p of x_Nd' (default manipulability)")
    parser.add_argument("--basis", default=None, choices=BASES,
                        help="null basis normalisation of x_N' (the controller's null_basis; "
                             "default euclidean)")
    parser.add_argument("--arm", default=None, choices=sorted(ARMS),
                        help="a named arm instead of --urdf (panda: example-robot-data's, "
                             "fingers locked)")
    parser.add_argument("--task", default=None, choices=sorted(NAMED_TASKS),
                        help="a named task instead of --task-axes (position: x,y,z; pose: x..rz)")
    parser.add_argument("--weighting", default="inertia", choices=WEIGHTINGS,
                        help="joint-space metric W of x_N' = J_N q' (inertia: IDIC, W = H)")
    parser.add_argument("--rate", type=float, default=1000.0,
                        help="Hz of joint states analysed (decimated by header stamp; "
                             "default 1000)")
    parser.add_argument("--urdf", default=None,
                        help="URDF of the arm (default: config/ddarm2.urdf)")
    parser.add_argument("--ee-frame", default=None,
                        help="end-effector frame of x = k(q) (default ee_link)")
    parser.add_argument("--task-axes", default=None, help="task coordinates, e.g. x,y (default)")
    parser.add_argument("--normal-axis", default=None, choices=["x", "y", "z", "-x", "-y", "-z"],
                        help="base axis of the contact normal for panel (f) (default x, or the "
                             "params file's contact normal)")
    parser.add_argument("--contact-threshold", type=float, default=1.0,
                        help="N of |f| above which the end-effector is in contact (default 1)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if not (args.rate > 0.0):
        print("analyze: --rate must be positive", file=sys.stderr)
        return 2
    if (args.bag is None) == (args.compare is None):
        print("analyze: give either one BAG or --compare BAG [BAG ...]", file=sys.stderr)
        return 2
    try:
        contact = resolve(args)
    except (OSError, ValueError, yaml.YAMLError, ModelError) as exc:
        print(f"analyze: --params-file {args.params_file}: {exc}", file=sys.stderr)
        return 2
    if args.compare is not None:
        return compare_bags(args)
    started = time.monotonic()
    try:
        arm = _arm(args)
        run = read_run(args.bag, arm.joint_names, period=1.0 / args.rate, progress=not args.quiet)
        sig = recompute(run, arm, kappa=args.kappa, weighting=args.weighting,
                        contact_threshold=args.contact_threshold, normal_axis=args.normal_axis,
                        basis=args.basis, objective=args.objective)
        if contact is not None:
            contact = dict(contact, Kd=gain_matrix(contact["Kd"], arm.m)[0],
                           Bd=gain_matrix(contact["Bd"], arm.m)[0])
            if contact["Kd"] is None or contact["Bd"] is None:
                raise AnalysisError(f"the params file's Kd/Bd do not fit the task (m = {arm.m})")
    except (ModelError, BagReadError, AnalysisError) as exc:
        print(f"analyze: {exc}", file=sys.stderr)
        return 2
    # after reading: a bad --out must not cost the read, but is reported before writing
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"analyze: cannot create '{args.out}': {exc}", file=sys.stderr)
        return 2
    # matplotlib only when there is a figure to draw
    from ddarm_idic.analysis.figures import write_figures

    result = metrics(sig, run, args.kappa, args.weighting, args.rate, args.contact_threshold,
                     arm=arm, contact=contact)
    paths = write_figures(sig, args.out, title=f"IDIC run {run.path.name}")
    (args.out / "metrics.json").write_text(json.dumps(result, indent=2))
    print_summary(result, args.out, paths, time.monotonic() - started)
    return 0


def resolve(args):
    """Fill the options not given from ``--params-file`` (then the defaults); return the contact
    and gains for the predicted force (None without a params file or a contact)."""
    contact = None
    if args.params_file is not None:
        config = yaml.safe_load(Path(args.params_file).read_text()) or {}
        ctl = (config.get("idic_controller") or {}).get("ros__parameters") or {}
        sim = (config.get("simulator") or {}).get("ros__parameters") or {}
        model = {
            "arm": ctl.get("arm") or None, "urdf": ctl.get("urdf_path") or None,
            "ee_frame": ctl.get("ee_frame"), "kappa": ctl.get("kappa"),
            "objective": ctl.get("objective"), "basis": ctl.get("null_basis"),
            "locked_joints": ctl.get("locked_joints") or None,
        }
        task = ctl.get("task", "axes")
        if task in NAMED_TASKS:
            model["task"] = task
        elif ctl.get("task_axes"):
            model["task_axes"] = ",".join(str(a) for a in ctl["task_axes"])
        for name, value in model.items():
            if getattr(args, name, None) is None and value is not None:
                setattr(args, name, value)
        if sim.get("wall_enabled", True):
            if sim.get("wall_normal"):
                normal = np.asarray(sim["wall_normal"], dtype=float)
                point = np.asarray(sim["wall_point"], dtype=float)
            else:  # the paper's wall: x = wall_position along the first task axis (x)
                normal, point = (np.array([1.0, 0.0, 0.0]),
                                 np.array([sim.get("wall_position", 0.65), 0.0, 0.0]))
            if args.normal_axis is None:
                args.normal_axis = normal.tolist()
            contact = {"point": point.tolist(),
                       "normal": (normal / np.linalg.norm(normal)).tolist(),
                       "stiffness": float(sim.get("wall_stiffness", 200000.0)),
                       "alpha": float(ctl.get("alpha", 0.8)),
                       "Kd": ctl.get("Kd", [900.0, 0.0, 0.0, 900.0]),
                       "Bd": ctl.get("Bd", [60.0, 0.0, 0.0, 60.0])}
    for name, value in DEFAULTS.items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    for name in ("arm", "task", "locked_joints"):
        if not hasattr(args, name):
            setattr(args, name, None)
    return contact


def _arm(args):
    locked = getattr(args, "locked_joints", None)
    urdf = args.urdf
    if args.arm is not None:
        if urdf is not None:
            raise ModelError("give either --arm or --urdf")
        spec = ARMS[args.arm]
        urdf, locked = spec.urdf_path(), locked or list(spec.locked_joints)
    task = args.task if args.task is not None else [a.strip() for a in args.task_axes.split(",")]
    return load_arm_model(urdf, ee_frame=args.ee_frame, task_axes=task,
                          locked_joints=locked or None)


def compare_bags(args) -> int:
    """``--compare``: one comparison run per bag, then the sheet, the JSON and the table."""
    from ddarm_idic.cli.compare import comparison_run_from_signals, format_table, write_comparison

    started = time.monotonic()
    labels = [bag.name for bag in args.compare]
    if args.labels is not None:
        labels = [label.strip() for label in args.labels.split(",")]
        if len(labels) != len(args.compare) or not all(labels):
            print(f"analyze: --labels needs {len(args.compare)} non-empty names, "
                  f"got '{args.labels}'", file=sys.stderr)
            return 2
    if len(set(labels)) != len(labels):
        print(f"analyze: the compared runs need distinct names (got {labels}); use --labels",
              file=sys.stderr)
        return 2
    runs = []
    try:
        arm = _arm(args)
        for bag, label in zip(args.compare, labels):
            data = read_run(bag, arm.joint_names, period=1.0 / args.rate, progress=not args.quiet)
            sig = recompute(data, arm, kappa=args.kappa, weighting=args.weighting,
                            contact_threshold=args.contact_threshold, normal_axis=args.normal_axis,
                            basis=args.basis, objective=args.objective)
            runs.append(comparison_run_from_signals(sig, label, source=str(bag)))
    except (ModelError, BagReadError, AnalysisError) as exc:
        print(f"analyze: {exc}", file=sys.stderr)
        return 2
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"analyze: cannot create '{args.out}': {exc}", file=sys.stderr)
        return 2
    document = write_comparison(runs, args.out, title="Recorded runs compared")
    print(format_table(document))
    print(f"compared {len(runs)} bags in {time.monotonic() - started:.1f} s: "
          f"{args.out / 'comparison.png'}, {args.out / 'comparison.json'}")
    return 0


def _mm(stats):
    return ("n/a" if not stats
            else f"max {stats['max'] * 1e3:.4f} mm, rms {stats['rms'] * 1e3:.4f} mm")


def print_summary(result: dict, out: Path, paths, seconds: float) -> None:
    force = result["contact_force"]
    err = result["tracking_error_m"]
    print(f"analysed {result['analysis']['states_analysed']} joint states of "
          f"{result['sim_duration_s']:.3f} s ({result['storage']} bag) in {seconds:.1f} s")
    print(f"  tracking error before contact : {_mm(err['before_contact'])}")
    print(f"  tracking error during contact : {_mm(err['during_contact'])}")
    print(f"  tracking error after contact  : {_mm(err['after_contact'])}")
    if force["peak_normal_N"] is not None:
        print(f"  contact force peak / mean     : {force['peak_normal_N']:.1f} N / "
              + (f"{force['mean_normal_in_contact_N']:.1f} N" if force["mean_normal_in_contact_N"]
                 is not None else "no contact"))
    if force["at_deepest_reference_N"] is not None:
        print(f"  force at the deepest x_d      : {force['at_deepest_reference_N']:.1f} N "
              f"(t = {force['deepest_reference_time_s']:.3f} s)")
    if result.get("orientation_error_rad"):
        o = result["orientation_error_rad"]["before_contact"]
        if o:
            print(f"  orientation error before contact: max {o['max'] * 1e3:.4f} mrad, "
                  f"rms {o['rms'] * 1e3:.4f} mrad")
    if force.get("settled_mean_predicted_N") is not None:
        print(f"  contact force settled mean    : {force['settled_mean_at_states_N']:.2f} N "
              f"(K_d-predicted {force['settled_mean_predicted_N']:.2f} N)")
    if force.get("deepest_point_predicted_N") is not None:
        print(f"  force at the deepest point    : {force['deepest_point_at_state_N']:.2f} N "
              f"(K_d-predicted {force['deepest_point_predicted_N']:.2f} N)")
    med = result.get("null_velocity_error_median") or {}
    if med.get("contact") is not None:
        print(f"  null velocity error median    : free {med['free']:.3g}, "
              f"contact {med['contact']:.3g}, impact max {med['impact_max']:.3g}")
    nerr = result["null_velocity_error"]
    if nerr:
        print(f"  null velocity error           : max {nerr['max']:.4g}, "
              f"rms {nerr['rms']:.4g} rad/s")
    lo, hi = result["manipulability_range"]
    print(f"  manipulability                : {lo:.4f} .. {hi:.4f}")
    if result["torque"]:
        peaks = ", ".join(f"{k} {v:.1f}" for k, v in result["torque"]["peak_abs_Nm"].items())
        print(f"  peak |torque| (N m)           : {peaks}")
    rec = result.get("recorder")
    if rec and rec.get("lost"):
        print(f"  WARNING: the recorder lost {rec['lost']} messages while recording")
    print(f"figures: {paths[0]} (+ {len(paths) - 1} panels), metrics: {out / 'metrics.json'}")


if __name__ == "__main__":
    sys.exit(main())
