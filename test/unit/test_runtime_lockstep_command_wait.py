"""runtime.pacing.CommandWait, the lockstep simulator's wait at a tick: the tick re-published every
period of wall time; from the timeout on the timeout applies, counted once per wait; the sleep
ends at the next re-publication, the timeout or the next executor turn, never negative."""

import pytest

from ddarm_idic.runtime.pacing import CommandWait


def test_republication_timeout_and_sleep():
    wait = CommandWait(start=10.0, timeout=1.0, republish_period=0.1)
    assert not wait.republish_due(10.05)
    assert wait.sleep(10.05, serve_at=10.2) == pytest.approx(0.05)  # until the re-publication
    assert wait.sleep(10.05, serve_at=10.06) == pytest.approx(0.01)  # until the executor turn
    assert wait.republish_due(10.1) and not wait.republish_due(10.15)
    assert wait.republish_due(10.25)  # late: the next one a period after this one
    assert wait.republish_at == pytest.approx(10.35)
    assert wait.expired(10.99) == 0
    wait.republish_at = 11.5
    assert wait.sleep(10.95, serve_at=12.0) == pytest.approx(0.05)  # until the timeout
    assert wait.expired(11.0) == 2 and wait.expired(11.2) == 1  # counted once
    assert wait.sleep(11.2, serve_at=12.0) == pytest.approx(0.3)  # timed out: re-publications
    assert wait.sleep(11.6, serve_at=12.0) == 0.0
    assert CommandWait(0.0, 0.0, 0.1).expired(0.0) == 2  # a zero timeout applies at once
