"""A managed node's transitions (``rclpy.lifecycle``) run as work that succeeds, fails with a
reason, or errs: the plumbing of the controller's lifecycle (docs/nodes.md "Lifecycle")."""

from __future__ import annotations

from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from . import parameters as P
from .rclpy_internal import guard_lifecycle_transitions

SUCCESS, FAILURE, ERROR = (TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE,
                           TransitionCallbackReturn.ERROR)


class ManagedNode(LifecycleNode):
    """Each transition runs the subclass's ``_configure``, ``_activate``, ``_deactivate``,
    ``_cleanup`` or ``_shutdown``; error processing runs ``_release``, and the subclass reports
    states with ``_publish_lifecycle(state, error)``. What a configure creates is registered
    with :meth:`own` and destroyed by :meth:`release_owned`. A transition the current state does
    not have is refused with a log line (rclpy's own handler raised inside the service)."""

    def __init__(self, name, **kwargs):
        super().__init__(name, **kwargs)
        self._owned = []  # (destroy, entity) of what configure created; cleanup destroys them
        self.quiet = False  # autostart's transitions: main() reports a failure, no status between
        self.finalized = False
        self.configure_error = None  # the StartupError of the last failed configure
        self.transition_error = ""  # why the last transition failed
        guard_lifecycle_transitions(self, self._rejected_transition)

    def on_configure(self, state):
        return self._transition("configure", self._configure)

    def on_activate(self, state):
        return self._transition("activate", self._activate)

    def on_deactivate(self, state):
        return self._transition("deactivate", self._deactivate)

    def on_cleanup(self, state):
        return self._transition("cleanup", self._cleanup)

    def on_shutdown(self, state):
        return self._transition("shutdown", self._shutdown)

    def on_error(self, state):
        """Error processing: everything released, unconfigured (finalized if that fails)."""
        try:
            self._release()
        except Exception as exc:
            self.get_logger().error(f"error processing failed ({exc}): finalized")
            self.finalized = True
            return FAILURE
        self.get_logger().error(
            f"error processing ({self.transition_error}): everything released, unconfigured")
        self._publish_lifecycle("unconfigured", self.transition_error)
        return SUCCESS

    def _transition(self, name, work):
        """Run one transition's ``work``: SUCCESS, FAILURE (a StartupError: bad parameters or
        model; the node stays in its state) or ERROR (anything else: error processing)."""
        try:
            work()
        except P.StartupError as exc:
            self.configure_error = exc
            self.transition_error = f"{name} failed: {exc}"
            self._release()
            if not self.quiet:  # autostart: main() prints it, once
                self.get_logger().error(self.transition_error)
                self._publish_lifecycle("unconfigured", self.transition_error)
            return FAILURE
        except ExternalShutdownException:  # Ctrl-C during configure's wait for the URDF
            self._release()
            return FAILURE
        except Exception as exc:
            self.transition_error = f"{name} failed: {type(exc).__name__}: {exc}"
            self.get_logger().error(f"{self.transition_error}; error processing")
            return ERROR
        self.transition_error = ""
        return SUCCESS

    def _rejected_transition(self, transition, state, available):
        self.get_logger().warn(
            f"rejected lifecycle transition '{transition}' in state '{state}' "
            f"(available: {', '.join(available) or 'none'}); nothing changed")

    def own(self, destroy, entity):
        """Register ``entity`` (destroyed with ``destroy`` at a release); returns it."""
        self._owned.append((destroy, entity))
        return entity

    def release_owned(self):
        while self._owned:
            destroy, entity = self._owned.pop()
            destroy(entity)
