"""The idic_controller's process: signals as a stop flag, ``autostart``, the spin loop, the exit.

:func:`run` is the node's ``main``: Ctrl-C and SIGTERM end the spin loop (then a real-time
controller's last command is the safe one), ``autostart`` configures and activates before
spinning (:func:`autostart`), and the statistics line is printed at exit.  docs/nodes.md
("Lifecycle"), docs/real_arm.md.
"""

from __future__ import annotations

import gc
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.executors import make_executor
from ddarm_idic.runtime import gc_pauses

SUCCESS = TransitionCallbackReturn.SUCCESS


def run(make_node, name, args=None):
    """Start the node ``make_node(stop_requested)`` and spin it until a signal or its shutdown
    transition; the exit code (2: bad parameters or model, printed as one line ``[name] error:
    ...``; 1: error processing at autostart; 0 otherwise)."""
    # Ctrl-C and SIGTERM only set a flag (rclpy's own handlers would shut the context down at
    # once and raise KeyboardInterrupt wherever the main thread is, inside a callback too): the
    # spin loop ends, and with the context still valid a real-time controller sends the safe
    # command as its last one (a JointGroupEffortController keeps applying the last command).
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = make_node(lambda: bool(stop))
        if node.autostart:
            code = autostart(node, name)
            if code is not None:
                return code
        executor = make_executor()
        executor.add_node(node)
        node.settle_process()  # gc.freeze() and lock_memory
        # Not spin(): EventsExecutor.spin() of the 7.1.6 wheels busy-waits (~75 % of a core when
        # idle) and ignores SIGINT.  Not spin_once() in a loop either: one Python round trip per
        # message.  spin_until_future_complete on a future that never completes, with a timeout,
        # stays in the executor between messages, idles at ~0 % and returns to see the flag.
        never = Future()
        while rclpy.ok() and not stop and not node.finalized:  # shutdown transition: exit
            executor.spin_until_future_complete(never, timeout_sec=0.1)
        if stop and node.scheduler is not None:
            node.scheduler.stop()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except P.StartupError as exc:  # autostart's own declaration
        print(f"[{name}] error: {exc}", file=sys.stderr, flush=True)
        return 2
    finally:
        if node is not None:
            if node.stats is not None:
                print(f"[{name}] {node.stats.summary()}; {gc_pauses.PROCESS.summary()}",
                      file=sys.stderr, flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
        # the frozen objects back to the collector, collected now: a frozen one is never freed,
        # and nanobind (ruckig's bindings) reports every instance still alive at exit as a leak
        node = None
        gc.unfreeze()
        gc.collect()
    return 0


def autostart(node, name):
    """``autostart``: configure and activate before spinning, as ``ros2 run`` always started
    the node.  None when active; else the exit code (2: bad parameters or model, printed as one
    line; 1: error processing, logged; 0: interrupted)."""
    node.quiet = True
    try:
        if node.trigger_configure() != SUCCESS:
            if node.configure_error is not None:
                print(f"[{name}] error: {node.configure_error}", file=sys.stderr, flush=True)
                return 2
            return 1 if node.transition_error else 0
        if node.trigger_activate() != SUCCESS:
            return 1
    finally:
        node.quiet = False
    return None
