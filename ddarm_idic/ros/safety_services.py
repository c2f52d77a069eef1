"""idic_controller's ~/stop and ~/resume (std_srvs/Trigger) and the guard of its envelope limits.

:func:`attach_safety` creates both services on a configured node (they call the scheduler:
``runtime/scheduler.py``, ``runtime/safety_latch.py``) and, with ``limits_read_only`` true, a
:class:`LimitsLock`: an on-set-parameters callback that refuses a set of any name in
``ENVELOPE_LIMITS`` with the reason.  docs/safety.md.
"""

from __future__ import annotations

from rcl_interfaces.msg import SetParametersResult
from std_srvs.srv import Trigger

from ddarm_idic.contract import topics as T
from ddarm_idic.contract.controller import ENVELOPE_LIMITS


class LimitsLock:
    """Refuses a set_parameters of an envelope limit (``names``) while ``limits_read_only``.

    Registered after the limits are declared (rclpy runs the on-set callbacks for a
    declaration too); :meth:`detach` removes it (a managed node's cleanup)."""

    def __init__(self, node, names=ENVELOPE_LIMITS):
        self.node, self.names = node, frozenset(names)
        node.add_on_set_parameters_callback(self._on_set)

    def reason(self, names) -> str | None:
        locked = [name for name in names if name in self.names]
        if not locked:
            return None
        return (f"{locked[0]}: refused, limits_read_only is true: the envelope limits "
                f"({', '.join(sorted(self.names))}) are read-only while the node runs (set them "
                "in the parameter file, or start with limits_read_only: false)")

    def _on_set(self, params) -> SetParametersResult:
        why = self.reason([p.name for p in params])
        return SetParametersResult(successful=why is None, reason=why or "")

    def detach(self):
        self.node.remove_on_set_parameters_callback(self._on_set)


def attach_safety(node, own, scheduler, guard):
    """~/stop and ~/resume of ``scheduler``'s configuration, and the lock of the limits (each
    registered with ``own``: released at cleanup).  ``guard(callback, service=True, name=...)``
    wraps each service's callback (the node's: an exception answers success false and latches
    the callback_error stop)."""

    def service(spec, call):
        def answer(request, response):  # the guard answers a call queued before a cleanup
            response.success, response.message = call()
            return response
        own(node.destroy_service, node.create_service(
            Trigger, spec.name, guard(answer, service=True, name=call.__name__)))

    service(T.STOP, scheduler.stop_request)
    service(T.RESUME, scheduler.resume_request)
    if node.get_parameter("limits_read_only").value:
        own(LimitsLock.detach, LimitsLock(node))
