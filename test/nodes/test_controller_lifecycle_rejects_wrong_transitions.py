"""A lifecycle transition the controller's current state does not have (activate or deactivate
while unconfigured, configure while inactive, by label or by id) is answered success = False
and logged, and changes nothing: the node stays up in its state (rclpy's own handler raised
inside the service callback, which ended the node).  The valid ones still work afterwards."""

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState

from conftest import wait_until
from lifecycle_client import change_state, lifecycle_state
from rclpy_peer import RosPeer

CTL = "idic_controller"


def by_id(peer, transition_id):
    request = ChangeState.Request(transition=Transition(id=transition_id))
    response = peer.call(ChangeState, f"/{CTL}/change_state", request, timeout=60.0)
    assert response is not None
    return response.success


def test_transitions_in_the_wrong_state_are_rejected(nodes, ros_env):
    ctl = nodes.start(CTL, "-p", "autostart:=false")
    log = lambda: nodes.log_text(ctl)  # noqa: E731
    with RosPeer(ros_env) as peer:
        assert wait_until(lambda: lifecycle_state(peer, CTL) == "unconfigured", 90.0), log()
        assert not change_state(peer, CTL, "activate")
        assert not by_id(peer, Transition.TRANSITION_DEACTIVATE)
        assert not change_state(peer, CTL, "no_such_transition")
        assert lifecycle_state(peer, CTL) == "unconfigured"
        assert wait_until(lambda: "rejected lifecycle transition 'activate' in state "
                          "'unconfigured' (available: configure, shutdown)" in log(), 10.0), log()
        assert f"rejected lifecycle transition 'id {Transition.TRANSITION_DEACTIVATE}'" in log()

        assert change_state(peer, CTL, "configure"), log()
        assert not change_state(peer, CTL, "configure")
        assert not by_id(peer, Transition.TRANSITION_DEACTIVATE)
        assert lifecycle_state(peer, CTL) == "inactive"
        assert "rejected lifecycle transition 'configure' in state 'inactive'" in log()

        assert change_state(peer, CTL, "activate"), log()
        assert lifecycle_state(peer, CTL) == "active"
        assert ctl.poll() is None, log()
        assert change_state(peer, CTL, "shutdown"), log()
        assert ctl.wait(timeout=60.0) == 0, log()
    assert "Traceback" not in log() and "Exception in" not in log()
