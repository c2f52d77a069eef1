"""Stand-in children for bringup's stop sequence (ROS-free): processes that report every stop
signal they get on stdout and, as told, die of SIGINT, ignore SIGINT, or ignore SIGINT and
SIGTERM; started through bringup's own ``Child`` (own process group, output captured)."""

from __future__ import annotations

import argparse
import os
import sys

from conftest import wait_until
from ddarm_idic.cli.bringup import Bringup, Child

STAND_IN = r"""
import os, signal, sys
ignored = sys.argv[1].split(",") if sys.argv[1] else []
def report(signum, frame):
    name = signal.Signals(signum).name
    os.write(1, f"got {name}\n".encode())
    if name not in ignored:  # die of it, as a process without a handler would
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
for sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(sig, report)
os.write(1, b"ready\n")
while True:
    signal.pause()
"""


def stand_in(name: str, ignores=()) -> Child:
    """A running stand-in child ``name`` that ignores the signals named in ``ignores``
    (e.g. ("SIGINT",)), once it has installed its handlers."""
    child = Child(name, [sys.executable, "-c", STAND_IN, ",".join(ignores)], dict(os.environ), capture=True)
    assert wait_until(lambda: "ready\n" in child.lines, timeout=30.0), list(child.lines)
    return child


def bringup_with(children, sigint_timeout: float, sigterm_timeout: float) -> Bringup:
    """A Bringup that owns ``children`` (no ROS: only its stop sequence is used)."""
    bringup = Bringup(argparse.Namespace(sigint_timeout=sigint_timeout, sigterm_timeout=sigterm_timeout))
    bringup.children = list(children)
    return bringup


def received(child: Child) -> list:
    """The stop signals ``child`` reported, in order (all of its output read)."""
    child.reader.join(timeout=30.0)
    return [line.split()[1] for line in child.lines if line.startswith("got ")]
