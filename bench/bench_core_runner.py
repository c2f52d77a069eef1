"""Benchmark 4: the paper scenario with the ROS-free core runner (the floor for the node version).
"""

from __future__ import annotations

import argparse

from bench.common import summary, write_result
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args(argv)
    arm = load_arm_model()
    config = ScenarioConfig()
    walls, errors, forces = [], [], []
    for _ in range(args.repetitions):
        result = run_scenario(arm, config)
        walls.append(result.wall_time)
        errors.append(result.max_free_motion_error())
        forces.append(result.peak_contact_force())
    payload = {
        "sim_duration_s": config.duration,
        "wall_time_s": summary(walls),
        "real_time_factor": summary([config.duration / w for w in walls]),
        "max_free_motion_error_m": max(errors),
        "peak_contact_force_N": max(forces),
    }
    path = write_result("core_runner", payload)
    print(
        f"core runner: {payload['wall_time_s']['median']:.2f} s wall for {config.duration} s "
        f"(RTF {payload['real_time_factor']['median']:.2f}) -> {path}"
    )
    return payload


if __name__ == "__main__":
    main()
