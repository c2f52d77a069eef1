"""runtime.pacing.Pacer: step k is due at the anchor + (k - anchor step) * dt; a loop more than
0.1 s late re-anchors (no burst to catch up), less late it keeps its schedule; each report window
gives the achieved real-time factor (sim time / wall time) and whether the loop fell behind."""

import pytest

from ddarm_idic.runtime.pacing import RESET_AFTER, Pacer


def test_due_times_and_re_anchoring():
    pacer = Pacer(dt=0.001, step=100, now=50.0, report_period=5.0)
    assert pacer.due(100) == 50.0 and pacer.due(350) == pytest.approx(50.25)
    pacer.fell_behind(now=50.30, step=250)  # 0.15 s late: beyond RESET_AFTER
    assert RESET_AFTER < 0.15 and pacer.due(250) == 50.30 and pacer.due(260) == pytest.approx(50.31)
    pacer.fell_behind(now=50.35, step=290)  # 0.01 s late: the schedule stays
    assert pacer.due(290) == pytest.approx(50.34)


def test_report_windows():
    pacer = Pacer(dt=0.001, step=0, now=0.0, report_period=5.0)
    assert pacer.window(4.999, 4999) is None
    rtf, seconds, behind = pacer.window(5.0, 2500)  # half the sim time of the wall time
    assert (rtf, seconds, behind) == (pytest.approx(0.5), 5.0, False)
    pacer.fell_behind(7.0, 3000)
    rtf, seconds, behind = pacer.window(10.0, 5000)
    assert rtf == pytest.approx(2.5 / 5.0) and seconds == pytest.approx(5.0) and behind
    assert pacer.window(15.0, 10000)[2] is False  # a new window forgets the old lateness
