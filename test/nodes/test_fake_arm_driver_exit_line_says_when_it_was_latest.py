"""fake_arm_driver's exit line names when its latest cycle was (``max_late_at_s``, s after its
loop started), not only how late: a soak's whole-run ``max_late_s`` of 0.33 s could not be placed
(start, the measured minutes or the stop). Here the driver is frozen (SIGSTOP) for 0.4 s about
1.5 s into a 3 s run: its latest cycle is that one, about 0.4 s late, at the freeze's time."""

import os
import re
import signal
import time

from conftest import wait_until

SUMMARY = re.compile(r"summary cycles=(\d+) late_cycles=(\d+) max_late_s=([\d.]+) .*"
                     r"max_late_at_s=([\d.]+)")
FREEZE_S = 0.4


def test_the_latest_cycle_is_placed_in_time(nodes):
    drv = nodes.start("fake_arm_driver", "-p", "duration:=3.0", "-p", "lock_memory:=false")
    assert wait_until(lambda: "fake ros2_control arm:" in nodes.log_text(drv), 60.0), \
        nodes.log_text(drv)
    announced = time.monotonic()  # the loop starts right after this line
    time.sleep(1.5)
    os.kill(drv.pid, signal.SIGSTOP)
    frozen_at = time.monotonic() - announced
    time.sleep(FREEZE_S)
    os.kill(drv.pid, signal.SIGCONT)
    assert drv.wait(timeout=30) == 0, nodes.log_text(drv)
    found = SUMMARY.search(nodes.log_text(drv))
    assert found, nodes.log_text(drv)
    cycles, late_cycles = int(found.group(1)), int(found.group(2))
    max_late, at = float(found.group(3)), float(found.group(4))
    assert late_cycles >= 1 and cycles > 1000, found.group(0)
    assert FREEZE_S - 0.05 <= max_late <= FREEZE_S + 0.25, found.group(0)
    # the late cycle was due while the driver was frozen
    assert frozen_at - 0.5 <= at <= frozen_at + FREEZE_S + 0.05, (frozen_at, found.group(0))
