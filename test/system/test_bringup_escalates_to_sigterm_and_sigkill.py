"""bringup's stop sequence: every child gets SIGINT; one still running after --sigint-timeout
gets SIGTERM, one still running after --sigterm-timeout gets SIGKILL, each stage announced; a
child that stops on SIGINT gets nothing more; the stop is reported as not clean (bringup then exits 1).
Stand-in children (bringup_stand_in_harness.py) report each signal they receive."""

import signal

from bringup_stand_in_harness import bringup_with, received, stand_in


def test_children_that_ignore_sigint_get_sigterm_then_sigkill(capsys):
    polite = stand_in("polite")
    deaf_to_int = stand_in("deaf_to_int", ignores=("SIGINT",))
    deaf_to_both = stand_in("deaf_to_both", ignores=("SIGINT", "SIGTERM"))
    children = (polite, deaf_to_int, deaf_to_both)
    bringup = bringup_with(children, sigint_timeout=3.0, sigterm_timeout=1.5)  # the defaults
    try:
        clean = bringup.stop_all()
    finally:
        for child in children:
            child.kill_group()
            child.proc.wait()
    assert not clean
    assert polite.proc.returncode == -signal.SIGINT and received(polite) == ["SIGINT"]
    assert deaf_to_int.proc.returncode == -signal.SIGTERM
    assert received(deaf_to_int) == ["SIGINT", "SIGTERM"]
    assert deaf_to_both.proc.returncode == -signal.SIGKILL
    # (whether it reported the SIGTERM before the SIGKILL depends on the scheduler; bringup's
    # announcements below say what was sent)
    assert received(deaf_to_both)[0] == "SIGINT"
    said = capsys.readouterr().out
    assert "[bringup] SIGTERM to ['deaf_to_int', 'deaf_to_both']" in said
    assert "[bringup] SIGKILL to ['deaf_to_both']" in said
    assert "deaf_to_both exited with code -9" in said


def test_children_that_stop_on_sigint_are_a_clean_stop(capsys):
    children = (stand_in("first"), stand_in("second"))
    bringup = bringup_with(children, sigint_timeout=60.0, sigterm_timeout=60.0)
    assert bringup.stop_all()
    assert [c.proc.returncode for c in children] == [-signal.SIGINT] * 2
    assert [received(c) for c in children] == [["SIGINT"], ["SIGINT"]]
    said = capsys.readouterr().out
    assert "SIGTERM" not in said and "SIGKILL" not in said
