"""runtime.status, the managed node's view: the lifecycle state comes first in the values, then
the controller's fields once configured; active, the message and level are the controller's;
inactive it says whether the stop ramp still sends the safe command; a failed transition is
level error with its reason until a transition succeeds; unknown states are refused."""

import pytest

from ddarm_idic.runtime.status import KEYS, ControllerStatus, LifecycleStatus


def test_lifecycle_view():
    view = LifecycleStatus()
    assert view.values() == [("lifecycle", "unconfigured")] and view.level == "ok"
    view.set_state("unconfigured", "configure failed: parameter 'alpha': must be in (0.0, 1.0]")
    assert view.level == "error" and "must be in (0.0, 1.0]" in view.message

    controller = ControllerStatus("lockstep")
    view = LifecycleStatus(controller, "inactive")
    assert [k for k, _ in view.values()] == ["lifecycle", *KEYS]
    assert view.message.startswith("inactive: not commanding")
    view.stopping_s = 0.1
    assert view.message == ("inactive: stopping, the safe command for 0.1 s (stop_ramp_time), "
                            "then none")
    view.set_state("active")
    assert view.stopping_s is None
    assert view.message == controller.message and view.level == "ok"
    controller.set(state_input="stale")
    assert view.level == "warn" and view.message == controller.message
    view.set_state("inactive")
    assert view.level == "ok"  # not commanding: a stale input is nobody's concern
    view.set_state("finalized")
    assert dict(view.values())["lifecycle"] == "finalized" and "finalized" in view.message
    with pytest.raises(ValueError):
        view.set_state("errorprocessing")  # a transition state, never shown
