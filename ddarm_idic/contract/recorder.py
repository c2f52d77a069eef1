"""The recorder's parameters: the bag, its storage, the topics and the subscriptions' queues.

:data:`RECORDER_PARAMETERS` (one Spec each). Table: docs/recording.md (generated).
"""

from __future__ import annotations

from . import topics as T
from .parameters import Spec, one_of

NODE_NAME = "recorder"
STORAGES = ("mcap", "sqlite3")
HISTORIES = T.HISTORIES
DEFAULT_TOPICS = [topic.name for topic in T.RECORDED]


def absolute_names(value):
    bad = [t for t in value if not t.startswith("/")]
    if not value or bad:
        return f"must be a non-empty list of absolute names, bad: {bad}"
    return None


def report_period_check(value):
    return None if value == 0.0 or value >= 0.1 else "must be 0 or >= 0.1 s"


S = Spec
RECORDER_PARAMETERS = (
    S("output", "", "bag folder to create; empty: rosbag2_YYYY_MM_DD-HH_MM_SS in the working "
      "directory. An existing path is never overwritten; a missing or unwritable parent folder "
      "(tried with a probe write, so also for root), or a file system with less than 4 MiB "
      "free, is refused at start (exit code 1)", read_only=True),
    S("storage", "mcap", "storage plugin", one_of(STORAGES), True,
      constraints=" | ".join(STORAGES)),
    S("topics", DEFAULT_TOPICS, "topics to record (absolute names): the package's topics "
      "(contract/topics.py) are subscribed at start with their contract types and QoS, others "
      "when the graph shows a publisher, with the QoS its publishers allow (reliable / "
      "transient local only if all offer it)", absolute_names, True),
    S("history", "keep_last", "subscription history: keep_last (queue_depth deep, the "
      "publisher never waits) | keep_all (no loss, the publisher blocks when the recorder "
      "lags)", one_of(HISTORIES), True, constraints=" | ".join(HISTORIES)),
    S("queue_depth", 100000, "KEEP_LAST depth of each subscription (messages; 100000: 4 s of "
      "25 kHz)", read_only=True, range=(1, 10_000_000)),
    S("max_batch", 5000, "most messages taken from one topic per drain round", read_only=True,
      range=(1, 1_000_000)),
    S("discovery_period", 0.5, "s of wall time between looks at the graph for topics still "
      "without subscription", read_only=True, range=(0.05, 60.0)),
    S("report_period", 0.0, "s of wall time between progress lines (counts), 0 or >= 0.1; 0: none, "
      "only the summary at the end", report_period_check, range=(0.0, 3600.0)),
)
del S
