"""An exception inside a transition of the controller (here its warm-up, made to raise) sends
it through error processing: the reason is logged, everything the configure created is
released and the node is unconfigured again, ~/status saying why (level ERROR).  The next
configure then succeeds (the parameters stay declared), and so do activate, deactivate,
cleanup and a configure after the cleanup; a state callback of the cleaned-up configuration that
the executor still had queued does nothing (seen under load: it used the destroyed wrench reader
and the node died).  In-process node on the test's own domain."""

import rclpy
from lifecycle_msgs.msg import State
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState

from conftest import CONFIG
from ddarm_idic.nodes.idic_controller import IdicControllerNode
from ddarm_idic.runtime.controller_runtime import ControllerRuntime


def current(node):
    return node._state_machine.current_state[1]  # rclpy has no public getter


def test_an_exception_in_a_transition_goes_through_error_processing(ros_env, monkeypatch, capfd):
    context = rclpy.Context()
    rclpy.init(args=[], context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]),
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = IdicControllerNode(context=context, cli_args=[
            "--ros-args", "--params-file", str(CONFIG), "-p", "autostart:=false"])
        assert current(node) == "unconfigured" and node.autostart is False

        def explode(self):
            raise RuntimeError("the warm-up exploded")

        with monkeypatch.context() as m:
            m.setattr(ControllerRuntime, "warm_up", explode)
            assert node.trigger_configure() == TransitionCallbackReturn.ERROR
        assert current(node) == "unconfigured"
        log = capfd.readouterr().err
        assert "configure failed: RuntimeError: the warm-up exploded; error processing" in log
        assert "error processing (configure failed: RuntimeError: the warm-up exploded)" in log
        assert node.scheduler is None and node._owned == []
        status = node.lifecycle_status
        assert status.level == "error" and "exploded" in status.message
        assert node.count_publishers("/effort_controller/commands") == 0

        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert current(node) == "inactive" and node.lifecycle_status.level == "ok"
        assert node.count_publishers("/effort_controller/commands") == 1
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        assert node.scheduler.active
        assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
        assert not node.scheduler.commanding  # nothing commanded (no state): no stop ramp
        assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
        assert current(node) == "unconfigured" and node.scheduler is None
        assert node.count_publishers("/effort_controller/commands") == 0
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert node._state_machine.current_state[0] == State.PRIMARY_STATE_INACTIVE
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        queued = node._state_sub.callback  # what the executor calls for a state
        state = JointState(name=["joint1", "joint2", "joint3"], position=[1.4, -2.2, -1.2],
                           velocity=[0.0] * 3)
        queued(serialize_message(state))  # active: a tick
        assert node.stats.ticks == 1
        assert node.trigger_shutdown() == TransitionCallbackReturn.SUCCESS
        assert current(node) == "finalized" and node.finalized
        queued(serialize_message(state))  # released (its readers destroyed): dropped
        assert node.stats.ticks == 1
    finally:
        if node is not None:
            node.destroy_node()
        context.try_shutdown()
