"""Real-time mode that cannot keep up logs the real-time factor it achieves.

500 kHz (2000 steps per 4 ms tick) is far beyond what a Python loop does on any machine,
so the achieved factor is well below 1; the warning comes every 5 s of wall time once the loop
runs (waited for on the node's own line: under load start-up alone took more than 25 s once).
"""

import re

from conftest import wait_until


def test_realtime_mode_logs_the_achieved_real_time_factor(nodes):
    sim = nodes.start("simulator", "-p", "mode:=realtime", "-p", "integration_rate:=500000.0")
    # a failure bound only (the warning's 5 s period is the node's, not checked here)
    assert wait_until(lambda: "achieved real-time factor" in nodes.log_text(sim), timeout=180.0), nodes.log_text(sim)
    assert nodes.stop(sim) == 0
    log = nodes.log_text(sim)
    factor = float(re.search(r"cannot keep up with 500000 Hz; achieved real-time factor ([0-9.]+)", log).group(1))
    assert 0.0 < factor < 0.5
    # stopped with Ctrl-C: it still reports what it simulated
    summary = re.search(r"summary steps=(\d+) .* real_time_factor=([0-9.e-]+)", log)
    assert summary and int(summary.group(1)) > 0 and float(summary.group(2)) < 0.5
