"""`scenario`: the paper's closed-loop scenario with the ROS-free core (no nodes, no DDS).

Prints the figures of merit and, with ``--out``, writes them to ``metrics_core.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ddarm_idic.core.model import ModelError, load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario


def scenario_metrics(result) -> dict:
    contact = result.contact_mask()
    null_error = np.abs(result.dx_N - result.dx_Nd).max(axis=1)
    return {
        "sim_duration_s": float(result.t[-1] + (result.t[1] - result.t[0])),
        "wall_time_s": result.wall_time,
        "max_free_motion_error_m": result.max_free_motion_error(),
        "first_contact_time_s": result.first_contact_time(),
        "peak_contact_force_N": result.peak_contact_force(),
        "mean_contact_force_N": float(np.linalg.norm(result.f[contact], axis=1).mean())
        if contact.any()
        else 0.0,
        "max_null_velocity_error": float(null_error.max()),
        "manipulability_range": [float(result.manipulability.min()), float(result.manipulability.max())],
        "peak_torque_Nm": np.abs(result.tau).max(axis=0).tolist(),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", default=None, help="URDF of the arm (default: config/ddarm2.urdf)")
    parser.add_argument("--duration", type=float, default=6.0, help="simulated seconds")
    parser.add_argument(
        "--integrator", default="semi_implicit_euler", choices=["semi_implicit_euler", "rk4"]
    )
    parser.add_argument("--out", type=Path, default=None, help="folder for metrics_core.json")
    args = parser.parse_args(argv)
    try:
        arm = load_arm_model(args.urdf)
    except ModelError as exc:
        print(f"scenario: {exc}", file=sys.stderr)
        return 2
    result = run_scenario(arm, ScenarioConfig(duration=args.duration, integrator=args.integrator))
    metrics = scenario_metrics(result)
    print("IDIC paper scenario, ROS-free core")
    print(f"  max free-motion tracking error : {metrics['max_free_motion_error_m'] * 1e3:.4f} mm")
    print(f"  peak contact force             : {metrics['peak_contact_force_N']:.1f} N")
    print(f"  mean contact force in contact  : {metrics['mean_contact_force_N']:.1f} N")
    print(f"  wall time                      : {metrics['wall_time_s']:.2f} s "
          f"for {metrics['sim_duration_s']:.2f} s simulated")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "metrics_core.json").write_text(json.dumps(metrics, indent=2))
        print(f"  metrics written to             : {args.out / 'metrics_core.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
