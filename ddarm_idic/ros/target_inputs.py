"""The idic_controller's driving inputs: ~/target_pose, ~/target_twist, ~/wrench_reference.

Each message is converted (``ros/conversions.py``) and handed to the runtime when it arrives
(``runtime/reference_source.py``, ``runtime/force_reference.py``): checked then, applied at the
next tick; a rejected one is logged with its reason (throttled per kind of fault) and changes
nothing.  docs/nodes.md, "Driving the arm".
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped

from ddarm_idic.contract import topics as T
from ddarm_idic.ros.conversions import pose_target, twist_target, wrench_reading
from ddarm_idic.ros.qos import profile

#: RELIABLE (a single "go there" is not lost), VOLATILE, KEEP_LAST 1: only the newest counts.
TARGET_QOS = profile(T.TARGET_POSE.qos)


def _kind(topic, why):
    """The throttle kind of a rejection: one per topic and kind of fault."""
    return f"{topic}-" + " ".join(why.split()[:2])


class TargetInputs:
    """The three subscriptions' callbacks on a ControllerRuntime (``topics``: what the node
    subscribes: (message type, topic, callback))."""

    def __init__(self, runtime):
        self.rt = runtime
        self.topics = ((PoseStamped, T.TARGET_POSE.private, self.on_pose),
                       (TwistStamped, T.TARGET_TWIST.private, self.on_twist),
                       (WrenchStamped, T.WRENCH_REFERENCE.private, self.on_wrench))

    def on_pose(self, msg):
        frame, position, quaternion = pose_target(msg)
        self._offer("target_pose", self.rt.source.offer_pose, frame,
                    ("position", position, "m"), ("orientation", quaternion, ""))

    def on_twist(self, msg):
        frame, linear, angular = twist_target(msg)
        self._offer("target_twist", self.rt.source.offer_twist, frame,
                    ("linear", linear, "m/s"), ("angular", angular, "rad/s"))

    def _offer(self, topic, offer, frame, *parts):
        """``offer(frame, *values)`` of a target on ``~/topic``: a rejection logged (throttled
        per kind), a target that takes over from another source announced once; ``parts``:
        (name, value, unit) for the announcement."""
        source = self.rt.source
        before = source.pending or source.source
        why = offer(frame, *(value for _, value, _ in parts))
        if why:
            self.rt.log(_kind(topic, why), "warn",
                        f"rejected ~/{topic}: {why}; keeping the previous target")
        elif before != topic:
            described = ", ".join(f"{name} {np.round(value, 6).tolist()} {unit}".rstrip()
                                  for name, value, unit in parts)
            self.rt.logger.info(f"~/{topic}: {described}; it drives from the next tick "
                                f"(was {before})")

    def on_wrench(self, msg):
        frame, force, torque, _ = wrench_reading(msg)
        reference = self.rt.force_reference
        before = (reference.active, reference.frame)
        why = reference.offer(frame, force, torque)
        if why:
            self.rt.log(_kind("wrench_reference", why), "warn",
                        f"rejected ~/wrench_reference: {why}; keeping f_d = "
                        f"{reference.describe()}")
        elif (reference.active, reference.frame) != before:
            self.rt.logger.info(f"~/wrench_reference: f_d = {reference.describe()} from the next "
                                "tick")
