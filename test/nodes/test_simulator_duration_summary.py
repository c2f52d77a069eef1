"""`duration`: after that much sim time the simulator logs a summary and exits 0.

lockstep_timeout = 0 with zero_torque lets it run without a controller (the arm
falls freely under zero torque; gravity is along -z, out of the plane).
"""

import re
import subprocess

from conftest import CONFIG, executable


def test_exits_zero_after_duration_with_a_summary(ros_env):
    proc = subprocess.run(
        [executable("simulator"), "--ros-args", "--params-file", str(CONFIG),
         "-p", "duration:=0.1", "-p", "lockstep_timeout:=0.0", "-p", "on_lockstep_timeout:=zero_torque"],
        env=ros_env, capture_output=True, text=True, timeout=120,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    match = re.search(r"\[simulator\]: summary (.*)", out)
    assert match, out
    fields = dict(item.split("=", 1) for item in match.group(1).split())
    assert int(fields["steps"]) == 2500  # 0.1 s at 25 kHz, a whole number of ticks
    assert float(fields["sim_time_s"]) == 0.1
    assert float(fields["wall_time_s"]) > 0.0
    assert float(fields["steps_per_s"]) > 0.0
    assert float(fields["peak_contact_force_N"]) == 0.0  # the arm never reaches the wall
    assert int(fields["lockstep_timeouts"]) == 25
