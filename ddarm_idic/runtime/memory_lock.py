"""Locking the process's memory into RAM (``mlockall``), as real-time control loops do.

A page of the controller that the kernel reclaims (a memory reclaimer such as DAMON's
``pageout`` scheme drops file-backed pages unused for a while; swap takes anonymous ones) must be
read back, or waited for while reclaim holds it, the next time a tick touches it: a stall of the
tick that no priority prevents. ``mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT)`` makes every
page the process has, and every page it faults in later, unevictable, without faulting in what
it has only reserved (``MCL_ONFAULT``, Linux 4.4: the resident size stays what it was).
ros2_control's ``controller_manager`` does the same (its ``lock_memory`` parameter).

It needs the memory-lock limit (``ulimit -l``, RLIMIT_MEMLOCK) at least the process's mapped
size or the CAP_IPC_LOCK capability; :func:`lock_memory` says why it could not.
"""

from __future__ import annotations

import ctypes
import errno
import os

MCL_CURRENT, MCL_FUTURE, MCL_ONFAULT = 1, 2, 4


def lock_memory(flags: int = MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT, libc=None) -> str | None:
    """Lock the process's pages (``mlockall(flags)``): None when done, else why not (one line
    with what to change)."""
    try:
        libc = libc or ctypes.CDLL(None, use_errno=True)
        mlockall = libc.mlockall
    except (OSError, AttributeError) as exc:  # not Linux / no libc symbol
        return f"mlockall is not available here ({exc})"
    if mlockall(flags) == 0:
        return None
    code = ctypes.get_errno()
    if code in (errno.ENOMEM, errno.EPERM):
        return (f"mlockall failed ({errno.errorcode.get(code, code)}: {os.strerror(code)}): "
                "the memory-lock limit (ulimit -l, RLIMIT_MEMLOCK) is below the process's size; "
                "raise it (e.g. '@realtime - memlock unlimited' in /etc/security/limits.conf, "
                "LimitMEMLOCK=infinity for a systemd unit) or grant CAP_IPC_LOCK")
    return f"mlockall failed ({errno.errorcode.get(code, code)}: {os.strerror(code)})"


def locked_kb(pid: int | str = "self") -> int | None:
    """VmLck of a process (kB): the size of its locked mappings (with MCL_ONFAULT: mapped, not
    all resident); None where /proc does not say."""
    return _status_kb(pid, "VmLck:")


def resident_kb(pid: int | str = "self") -> int | None:
    """VmRSS of a process (kB); None where /proc does not say."""
    return _status_kb(pid, "VmRSS:")


def describe_locked(pid: int | str = "self") -> str:
    """'N MB mapped locked, M MB resident' of a process that locked its memory."""
    locked, resident = locked_kb(pid), resident_kb(pid)
    mb = lambda kb: "?" if kb is None else f"{kb / 1024:.0f}"  # noqa: E731
    return f"{mb(locked)} MB of mappings locked (on fault), {mb(resident)} MB resident"


def _status_kb(pid, key):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith(key):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None
