"""lock_memory: the controller in ``mode: realtime`` and fake_arm_driver lock their pages after
their start (mlockall, on fault), as controller_manager does: the process's VmLck is then above 0
and one line says so; where the memory-lock limit does not allow it (an unprivileged CI user
with ulimit -l 8 MB), one warning names the limit and VmLck stays 0: either way the log and the
kernel's figure agree. ``lock_memory:=false`` and lockstep lock nothing."""

import re
import time

from conftest import REPO, wait_until
from ddarm_idic.contract import topics as T
from ddarm_idic.runtime.memory_lock import locked_kb

REAL_ARM = REPO / "config" / "real_arm.yaml"
LOCKED = re.compile(r"memory locked \(mlockall\): (\d+) MB of mappings locked \(on fault\), "
                    r"(\d+) MB resident")
REFUSED = "lock_memory: mlockall failed"


def said(nodes, proc):
    log = nodes.log_text(proc)
    return LOCKED.search(log) or (REFUSED in log and log)


def test_realtime_controller_and_driver_lock_or_say_why_not(nodes):
    drv = nodes.start("fake_arm_driver", params_file=REAL_ARM)
    ctl = nodes.start("idic_controller", "-r", f"{T.WRENCH.name}:={T.BROADCASTER_WRENCH.name}",
                      params_file=REAL_ARM)
    for proc in (drv, ctl):
        assert wait_until(lambda: said(nodes, proc), 90.0), nodes.log_text(proc)
        found = said(nodes, proc)
        if isinstance(found, re.Match):
            assert int(found.group(1)) > 0 and int(found.group(2)) > 0
            assert locked_kb(proc.pid) > 0  # the kernel says so too
        else:
            assert "ulimit -l" in found and locked_kb(proc.pid) == 0, found
    assert nodes.log_text(ctl).count("memory locked") + nodes.log_text(ctl).count(REFUSED) == 1
    assert nodes.stop(ctl) == 0 and nodes.stop(drv) == 0


def test_not_asked_or_lockstep_nothing_is_locked(nodes):
    ctl = nodes.start("idic_controller", "-p", "mode:=realtime", "-p", "use_sim_time:=false",
                      "-p", "lock_memory:=false", log_name="realtime_unlocked")
    lockstep = nodes.start("idic_controller", "-r", "__node:=lockstep_controller",
                           log_name="lockstep_controller")
    for proc in (ctl, lockstep):
        assert wait_until(lambda: "IDIC controller ready" in nodes.log_text(proc), 90.0), \
            nodes.log_text(proc)
    time.sleep(2.0)  # the window of the negative check: a lock follows the activate at once
    for proc in (ctl, lockstep):
        assert locked_kb(proc.pid) == 0, nodes.log_text(proc)
        assert "memory locked" not in nodes.log_text(proc)
        assert REFUSED not in nodes.log_text(proc)
    assert nodes.stop(ctl) == 0 and nodes.stop(lockstep) == 0
