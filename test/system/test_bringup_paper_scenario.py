"""End to end: the paper's 6 s scenario through `bringup` (three node processes, lockstep
over DDS) tracks the circle in free motion and presses on the wall with the expected force.

Lockstep holds each command over exactly one 4 ms period, so the distributed loop must
reproduce the ROS-free closed loop of the core (same integrator, same ticks) to
rounding; the force is also checked against the impedance estimate at the deepest
point: K_d (x_d - x_wall) = 900 N/m * 0.05 m = 45 N plus the inertial and damping
terms of the impedance (x_d'' there is the centripetal -R theta'^2 ~ -0.96 m/s^2).
"""

import json
import subprocess

from conftest import CONFIG, executable

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import run_scenario


def test_paper_scenario_through_bringup(ros_env, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(
        [executable("bringup"), "--params-file", str(CONFIG), "--mode", "lockstep",
         "--duration", "6.6", "--out", str(out),
         "--sigint-timeout", "60"],  # a clean stop is checked, not how fast it is under load
        env=ros_env, capture_output=True, text=True, timeout=400,
    )
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    m = json.loads((out / "metrics_nodes.json").read_text())
    print("\n".join(line for line in proc.stdout.splitlines() if line.startswith("  ")))

    sim = m["simulator"]
    info = text[-3000:]  # the figures and the last log lines, should an assertion fail
    assert sim["steps"] == 165000 and sim["commands"] == 1650 and sim["rejected_commands"] == 0, info
    # the controller's 250 Hz error: bringup's monitor misses the first ticks while it discovers the
    # late-started controller (1455-1538 of 1651 seen in fresh-clone runs); the free-motion part must
    # still be covered by most of its 793 ticks
    assert m["task_error_messages"] >= 1400, info
    assert m["max_free_motion_error_m"] < 1.0e-4, info  # below 0.1 mm before the first contact
    assert m["first_contact_source"] == "simulator", info
    assert 3.1 < m["first_contact_time_s"] < 3.3, info  # path start 0.5 s + ~2.67 s to reach x = 0.65
    force = m["contact_force_at_path_midpoint_N"]
    assert m["path_midpoint_time_s"] == 3.5, info
    assert 45.0 < force < 60.0, info

    # the same loop without ROS (path shifted by the 0.5 s start delay)
    core = run_scenario(load_arm_model())
    k_mid = int(round(3.0 * 250))
    core_force = float(abs(core.f[k_mid][0]))
    assert abs(force - core_force) < 0.01 * core_force, (force, core_force, info)
    assert abs(m["max_free_motion_error_m"] - core.max_free_motion_error()) < 0.01 * core.max_free_motion_error(), info
    assert abs(sim["peak_contact_force_N"] - core.peak_contact_force()) < 0.01 * core.peak_contact_force(), info
