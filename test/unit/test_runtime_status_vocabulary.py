"""runtime.status: the controller status changes only when a field gets a new value, has a fixed
key order and vocabulary (booleans as true/false; which source drives the target), is a
warning exactly while the input is stale, and refuses unknown fields and states."""

import pytest

from ddarm_idic.runtime.status import KEYS, ControllerStatus


def test_status_changes_values_and_level():
    status = ControllerStatus("lockstep", holding_for_reference=True)
    assert [key for key, _ in status.values()] == list(KEYS)
    assert dict(status.values()) == {
        "mode": "lockstep", "state_input": "none", "reference": "none",
        "holding_for_reference": "true", "wrench_publishers": "0", "source": "reference"}
    assert status.level == "ok" and "wait_for_reference" in status.message
    assert status.set(holding_for_reference=False, state_input="valid")
    assert not status.set(state_input="valid")  # no change, nothing to publish
    assert status.set(wrench_publishers=1) and dict(status.values())["wrench_publishers"] == "1"
    assert status.set(state_input="stale") and status.level == "warn"
    assert status.set(state_input="valid", reference="received") and status.level == "ok"
    assert status.message == "controlling: following the reference"
    assert status.set(source="target_pose")
    assert status.message == "controlling: following ~/target_pose"
    assert status.set(source="reference")
    assert status.message == "controlling: following the reference"
    with pytest.raises(KeyError):
        status.set(mode="timer")
    with pytest.raises(ValueError):
        status.set(source="joystick")
    with pytest.raises(ValueError):
        status.set(state_input="lost")
