"""A second Ctrl-C while bringup waits for its children to stop on SIGINT escalates at once:
the child that ignores SIGINT gets SIGTERM without waiting out --sigint-timeout (here 10 min).
The second signal is a real SIGINT to this process, taken by bringup's own signal handlers; it
is sent only once the child has reported the first SIGINT (an event, not a delay)."""

import os
import signal
import threading

from bringup_stand_in_harness import bringup_with, received, stand_in
from conftest import wait_until

NEVER = 600.0  # s: --sigint-timeout and --sigterm-timeout no test run waits out
BOUND = 60.0  # s: failure bound; escalation missing, the child is killed after it


def test_second_sigint_sends_sigterm_at_once(capsys):
    child = stand_in("deaf_to_int", ignores=("SIGINT",))
    bringup = bringup_with([child], sigint_timeout=NEVER, sigterm_timeout=NEVER)
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    escalated_by_us = threading.Event()

    def second_ctrl_c():
        # only to bringup's handler (pytest's own would abort the session)
        if (wait_until(lambda: "got SIGINT\n" in child.lines, timeout=BOUND)
                and signal.getsignal(signal.SIGINT) == bringup._on_signal):
            os.kill(os.getpid(), signal.SIGINT)  # handled in the main thread, inside stop_all
        if wait_until(lambda: child.poll() is not None, timeout=BOUND):
            return
        escalated_by_us.set()  # bringup did not escalate: unblock stop_all, fail below
        child.signal(signal.SIGKILL)

    helper = threading.Thread(target=second_ctrl_c, daemon=True)
    try:
        bringup.install_signal_handlers()
        helper.start()
        clean = bringup.stop_all()
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        child.kill_group()
        child.proc.wait()
        helper.join(timeout=BOUND)
    assert not escalated_by_us.is_set(), "bringup did not escalate on the second SIGINT"
    assert bringup.signals == [signal.SIGINT]  # the second Ctrl-C, recorded by bringup's handler
    assert received(child) == ["SIGINT", "SIGTERM"]
    assert child.proc.returncode == -signal.SIGTERM
    assert not clean
    assert "[bringup] SIGTERM to ['deaf_to_int']" in capsys.readouterr().out
