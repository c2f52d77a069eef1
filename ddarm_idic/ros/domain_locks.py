"""ROS domain ids for the processes of tests and benchmarks, one run per id on this machine.

Every test that starts nodes (``test/conftest.py``, ``ros_env``) and every benchmark
(:func:`bench.procs.bench_env`) holds an exclusive lock on its id for as long as it runs: a lock
file per id in ``$DDARM_IDIC_DOMAIN_LOCK_DIR`` (``/tmp/ddarm_idic_ros_domains``), shared by every
process on the machine. So a test suite beside a benchmark (or two clones' suites) never shares a
domain with it: a test's simulator that joined a soak's domain would feed its ``/joint_states`` to
the soak's controller.
"""

from __future__ import annotations

import fcntl
import itertools
import os
from pathlib import Path

DOMAIN_LOCK_DIR = Path(os.environ.get("DDARM_IDIC_DOMAIN_LOCK_DIR", "/tmp/ddarm_idic_ros_domains"))
MAKE_DEMO_DOMAIN_ID = 77  # the Makefile's DEMO_ROS_DOMAIN_ID: a demo beside the tests stays apart
#: ids 1..232 are valid for Fast DDS (its port formula); 0 is the user's default, 77 the demo's
DOMAIN_IDS = [d for d in range(1, 233) if d != MAKE_DEMO_DOMAIN_ID]
_domain_offset = itertools.count(os.getpid() * 7)


def try_lock(domain: int):
    """The open lock file of ``domain`` when its lock was free (held until closed), else None."""
    DOMAIN_LOCK_DIR.mkdir(parents=True, exist_ok=True)
    handle = open(DOMAIN_LOCK_DIR / f"{domain}.lock", "a")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        return None
    return handle


def acquire_domain_id(ids=DOMAIN_IDS):
    """(domain id, open lock file): the first of ``ids`` from a moving (pid-dependent) offset
    whose lock is free, so that parallel runs rarely contend for the same file."""
    start = next(_domain_offset)
    for i in range(len(ids)):
        domain = ids[(start + i) % len(ids)]
        handle = try_lock(domain)
        if handle is not None:
            return domain, handle
    raise RuntimeError(f"all ROS domain ids {ids} are locked in {DOMAIN_LOCK_DIR}")
