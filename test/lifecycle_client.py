"""Test side of a managed node's lifecycle services (no tests here; imported by the tests).

:func:`change_state` asks ``/<node>/change_state`` for a transition by its label (configure,
activate, deactivate, cleanup, shutdown), :func:`lifecycle_state` asks ``/<node>/get_state``;
both through a :class:`~rclpy_peer.RosPeer`.
"""

from __future__ import annotations

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState


def change_state(peer, node: str, label: str, timeout: float = 120.0) -> bool:
    """The ChangeState response's ``success`` (a configure loads the model and warms up: slow)."""
    request = ChangeState.Request(transition=Transition(label=label))
    response = peer.call(ChangeState, f"/{node}/change_state", request, timeout=timeout)
    assert response is not None, f"/{node}/change_state did not answer '{label}' in {timeout} s"
    return bool(response.success)


def lifecycle_state(peer, node: str, timeout: float = 30.0):
    """The node's lifecycle state label (None: no answer)."""
    response = peer.call(GetState, f"/{node}/get_state", GetState.Request(), timeout=timeout)
    return None if response is None else response.current_state.label
