"""rclpy QoS profiles and endpoints built from the contract's topics (``contract/topics.py``).

:func:`profile` turns a contract :class:`~ddarm_idic.contract.topics.Qos` into a QoSProfile;
:func:`publisher` / :func:`subscription` create an endpoint of a contract topic with its type
and QoS. Topics and QoS: docs/interfaces.md.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ddarm_idic.contract import topics as T
from ddarm_idic.contract.topics import Qos, Topic

_RELIABILITY = {"reliable": ReliabilityPolicy.RELIABLE,
                "best_effort": ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {"volatile": DurabilityPolicy.VOLATILE,
               "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}
_HISTORY = {"keep_last": HistoryPolicy.KEEP_LAST, "keep_all": HistoryPolicy.KEEP_ALL}


def profile(qos: Qos) -> QoSProfile:
    """The rclpy profile of a contract QoS."""
    return QoSProfile(history=_HISTORY[qos.history], depth=qos.depth,
                      reliability=_RELIABILITY[qos.reliability],
                      durability=_DURABILITY[qos.durability])


@lru_cache(maxsize=None)
def message_class(msgtype: str):
    """The rclpy message (or service) class of ``pkg/msg/Name``."""
    package, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def publisher(node, topic: Topic, qos: Qos | None = None, **kwargs):
    """A publisher of ``topic`` (its type; its QoS unless ``qos``)."""
    return node.create_publisher(message_class(topic.type), topic.name,
                                 profile(qos or topic.qos), **kwargs)


def subscription(node, topic: Topic, callback, qos: Qos | None = None, **kwargs):
    """A subscription of ``topic`` (its type; its QoS unless ``qos``)."""
    return node.create_subscription(message_class(topic.type), topic.name, callback,
                                    profile(qos or topic.qos), **kwargs)


def adapted_flags(offered) -> tuple[bool, bool]:
    """(reliable, transient_local) a subscription can request from all ``offered`` profiles.

    As rosbag2 does: RELIABLE only if every publisher offers it, TRANSIENT_LOCAL only if
    every publisher offers it (a request above an offer matches nothing).
    """
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    transient = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return reliable, transient


#: The controller's record of the run (contract/topics.py: RECORD_QOS).
RECORD_QOS = profile(T.RECORD_QOS)
#: The controller's writer of /effort_controller/commands (contract/topics.py).
COMMAND_WRITER_QOS = profile(T.COMMAND_WRITER_QOS)
