"""Benchmark 1: the controller tick without DDS, over the paper scenario's states (and the Panda's).

State in -> torque out with the full IDIC computation (decomposition, h_N, x_Nd',
x_Nd'', limits and finiteness checks), timed per tick; repeated over the whole
list of states several times.  Reports median and p99 per repetition, and the CPU
time per tick of each repetition (less sensitive than wall time to other processes
on a shared machine).  The kernels run compiled by numba unless DDARM_IDIC_NO_JIT=1
(or numba is missing); the JSON says which.

The same is timed for the Panda analogue (7 joints, pose task m = 6, r = 1, V orthonormal
in H; and the position task m = 3, r = 4) over the states of its core scenario, under
``panda_pose`` and ``panda_position`` in the JSON (target: pose tick <= 100 us median).
"""

from __future__ import annotations

import argparse
import importlib.metadata
import time

import numpy as np

from bench.common import summary, write_result
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, panda_scenario, run_scenario, task_reference
from ddarm_idic.core.small_linalg import JIT_ENABLED


def scenario_states(arm):
    """(q, q', f, x_d, x_d', x_d'') at every control tick of the paper scenario."""
    config = ScenarioConfig()
    result = run_scenario(arm, config)
    states = []
    for k, t in enumerate(result.t):
        x_d, dx_d, ddx_d = config.path.sample(t)
        states.append((result.q[k], result.dq[k], result.f[k], TaskReference(x_d, dx_d, ddx_d)))
    return states


def panda_states(task):
    """(arm, config, states) of the Panda scenario's control ticks for ``task``."""
    from ddarm_idic.core.robots import load_named_arm

    arm = load_named_arm("panda", task)
    config = panda_scenario(arm)
    result = run_scenario(arm, config)
    states = [
        (result.q[k], result.dq[k], result.f[k], task_reference(arm, config.path, t))
        for k, t in enumerate(result.t)
    ]
    return arm, config, states


def time_repetitions(controller, states, repetitions):
    """{tick_median_us, tick_p99_us, tick_cpu_us} summaries over ``repetitions`` passes."""
    time_ticks(controller, states[:50])  # warm-up
    medians, p99s, cpu = [], [], []
    for _ in range(repetitions):
        cpu_start = time.process_time()
        durations = time_ticks(controller, states)
        cpu.append((time.process_time() - cpu_start) / len(states) * 1e6)
        medians.append(np.median(durations))
        p99s.append(np.percentile(durations, 99))
    return {"tick_median_us": summary(medians), "tick_p99_us": summary(p99s),
            "tick_cpu_us": summary(cpu)}


def time_ticks(controller, states):
    controller.reset()
    durations = np.empty(len(states))
    clock = time.perf_counter_ns
    for i, (q, dq, f, reference) in enumerate(states):
        start = clock()
        out = controller.compute(q, dq, f, reference)
        if not np.all(np.isfinite(out.tau)):  # the safety check a node does on every tick
            raise RuntimeError("non-finite torque")
        durations[i] = clock() - start
    return durations / 1e3  # us


def _numba_version():
    try:
        return importlib.metadata.version("numba")
    except importlib.metadata.PackageNotFoundError:
        return None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args(argv)
    arm = load_arm_model()
    states = scenario_states(arm)
    controller = IdicController(arm)
    planar = time_repetitions(controller, states, args.repetitions)
    payload = {
        "ticks_per_repetition": len(states),
        **planar,
        "jit": {"enabled": JIT_ENABLED, "numba": _numba_version() if JIT_ENABLED else None},
        "targets": {"tick_median_us": 50, "tick_p99_us": 150},
    }
    for task in ("pose", "position"):
        panda, config, panda_ticks = panda_states(task)
        controller = IdicController(panda, config.gains, basis=config.basis,
                                    objective=config.objective)
        payload[f"panda_{task}"] = {
            "n": panda.n, "m": panda.m, "r": panda.r, "basis": config.basis,
            "ticks_per_repetition": len(panda_ticks),
            **time_repetitions(controller, panda_ticks, args.repetitions),
            "targets": {"tick_median_us": 100} if task == "pose" else {},
        }
    path = write_result("controller_tick", payload)
    print(
        f"controller tick ({'numba' if JIT_ENABLED else 'numpy, no JIT'}): "
        f"median {payload['tick_median_us']['median']:.1f} us, "
        f"p99 {payload['tick_p99_us']['median']:.1f} us, "
        f"cpu {payload['tick_cpu_us']['median']:.1f} us/tick "
        f"(medians of {args.repetitions} runs) -> {path}"
    )
    for task in ("pose", "position"):
        entry = payload[f"panda_{task}"]
        print(
            f"  Panda {task} (m = {entry['m']}, r = {entry['r']}): "
            f"median {entry['tick_median_us']['median']:.1f} us, "
            f"p99 {entry['tick_p99_us']['median']:.1f} us, "
            f"cpu {entry['tick_cpu_us']['median']:.1f} us/tick"
        )
    return payload


if __name__ == "__main__":
    main()
