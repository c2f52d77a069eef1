"""A managed node's lifecycle state, asked without blocking (lifecycle_msgs/srv/GetState).

:class:`LifecycleStateWatch` is polled from a spin loop (bringup, launch_gate, docs/nodes.md
"Lifecycle"): each :meth:`~LifecycleStateWatch.poll` takes the answer that came, sends the next
request once the service is there and returns the newest state label.
"""

from __future__ import annotations

from lifecycle_msgs.srv import GetState


class LifecycleStateWatch:
    """The state of the managed node whose GetState service is ``service``."""

    def __init__(self, node, service: str):
        self.service = service
        self._client = node.create_client(GetState, service)
        self._future = None
        self.label = None  # the newest state reported (None: none yet)

    def poll(self):
        """The newest state label received; asks again when no request is in flight."""
        future = self._future
        if future is not None and future.done():
            self._future = None
            response = future.result()
            if response is not None:
                self.label = response.current_state.label
        if self._future is None and self._client.service_is_ready():
            self._future = self._client.call_async(GetState.Request())
        return self.label
