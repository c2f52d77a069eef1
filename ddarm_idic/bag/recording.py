"""The recorder's bookkeeping, ROS-free: per-topic counters, the summary it stores in the bag and
logs, the close reserve, and offered QoS in the bag's metadata form (docs/recording.md).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.interfaces import (
    Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime,
)

from .files import SequenceTracker

#: Bytes kept free in the bag folder (a placeholder file, deleted before the bag is closed), so
#: that on a disk that fills up the last chunk, the summary and metadata.yaml still fit.
RESERVE_BYTES = 2 * 1024 * 1024
RESERVE_NAME = ".ddarm_idic_reserve"
INFINITE_NS = 2**63 - 1
#: key of the summary in the bag's custom_data
SUMMARY_KEY = "ddarm_idic.recorder"


@dataclass
class TopicRecord:
    """One recorded topic: its subscription, bag connection and counters."""

    name: str
    msgtype: str
    reliable: bool
    transient_local: bool
    subscription: object = None
    connection: object = None
    received: int = 0
    written: int = 0
    sequence: SequenceTracker = field(default_factory=SequenceTracker)
    #: a MessageFeed (bag/step_feed.py) when the recorder's own process hands the topic over
    #: (in-process recording): no subscription, nothing to lose, one publisher
    feed: object = None
    #: a publisher of the topic was in the graph while recording (a feed is one)
    publisher_seen: bool = False

    def summary(self, published=()) -> dict:
        """The topic's counts; ``published``: the message counts its publishers reported (a
        subscribed topic then also counts what they published after the last one taken)."""
        out = {
            "type": self.msgtype,
            "received": self.received,
            "written": self.written,
            "lost": self.sequence.lost,
            "before_first": self.sequence.missed_at_start,
            "after_last": 0,
            "publishers_seen": len(self.sequence.streams),
        }
        if self.feed is not None:
            out["publishers_seen"] = 1 if self.received else 0
            out["in_process"] = True
        elif published:
            out["published"] = sum(published)
            out["after_last"] = self.sequence.after_last(published)
        return out


def recording_summary(bag, storage, history, queue_depth, records: dict, busy: float,
                      first_take, last_take, reports=()) -> dict:
    """The summary of a recording: per topic (``records``: name -> TopicRecord, or None/False
    for a topic without subscription) and in all; ``busy``: s spent taking and writing;
    ``reports``: the publication counts publishers reported, one {topic: count} each."""
    published = {}
    for report in reports:
        for name, count in report.items():
            published.setdefault(name, []).append(count)
    topics = {name: r.summary(published.get(name, ())) for name, r in records.items() if r}
    return {
        "bag": str(bag),
        "storage": storage,
        "history": history,
        "queue_depth": queue_depth,
        "topics": topics,
        "not_recorded": sorted(n for n, r in records.items() if not r or not r.received),
        # of those, the topics no publisher offered while recording (a planar task's
        # /idic/orientation_error): nothing was there to lose
        "no_publisher": sorted(n for n, r in records.items()
                               if r is None or (r and not r.received and not r.publisher_seen
                                                and r.feed is None)),
        "received": sum(t["received"] for t in topics.values()),
        "written": sum(t["written"] for t in topics.values()),
        "lost": sum(t["lost"] for t in topics.values()),
        "after_last": sum(t["after_last"] for t in topics.values()),
        "busy_seconds": round(busy, 3),
        "active_seconds": round(last_take - first_take, 3) if first_take else 0.0,
    }


def publication_counts(values) -> tuple[dict, list]:
    """({topic: count}, [what was not a topic and a count]) of a /publication_counts report's
    ``values`` (key: an absolute topic name, value: a non-negative integer)."""
    counts, bad = {}, []
    for item in values:
        key, value = item.key, item.value
        if key.startswith("/") and value.isdigit() and value.isascii():
            counts[key] = int(value)
        else:
            bad.append(f"{key}: {value}")
    return counts, bad


def summary_text(verb: str, summary: dict) -> tuple[str, str | None]:
    """(the counts, a warning or None) of a summary, as the recorder logs them."""
    lines = [f"{verb} {summary['written']} messages into {summary['bag']}:"]
    for name, t in summary["topics"].items():
        lines.append(
            f"  {name}: received {t['received']}, written {t['written']}, lost {t['lost']}"
            + (f", {t['before_first']} published before the first recorded one"
               if t["before_first"] else "")
            + (f", {t['after_last']} published after the last recorded one (of "
               f"{t['published']} its publishers reported)" if t.get("after_last") else "")
            + (" (in-process)" if t.get("in_process") else ""))
    unpublished = set(summary.get("no_publisher", ()))
    silent = [n for n in summary["not_recorded"] if n not in unpublished]
    if silent:
        lines.append(f"  no messages: {', '.join(silent)}")
    if unpublished:
        lines.append(f"  not published (no publisher while recording): "
                     f"{', '.join(sorted(unpublished))}")
    if summary["busy_seconds"] > 0:
        lines.append(f"  {summary['written'] / summary['busy_seconds']:.0f} msgs/s while busy "
                     f"({summary['busy_seconds']:.2f} s taking and writing in "
                     f"{summary['active_seconds']:.2f} s from the first to the last message)")
    warnings = []
    if summary["lost"] or summary["written"] != summary["received"]:
        warnings.append(f"{summary['lost']} messages lost (publication sequence gaps), "
                        f"{summary['received'] - summary['written']} received but not written: "
                        "raise queue_depth or use history keep_all")
    if summary.get("after_last"):
        warnings.append(f"{summary['after_last']} messages lost after the last one taken "
                        "(published, as their publishers reported, but not received before "
                        "the recording stopped)")
    return "\n".join(lines), "; ".join(warnings) or None


def make_reserve(folder: Path) -> Path:
    """Write the close reserve into the bag ``folder`` (OSError when there is no room)."""
    path = Path(folder) / RESERVE_NAME
    try:
        with open(path, "wb") as f:
            f.write(b"\0" * RESERVE_BYTES)
            f.flush()
            os.fsync(f.fileno())
    except OSError:
        release_reserve(path)
        raise
    return path


def release_reserve(path) -> None:
    """Delete the close reserve (room for the last chunk, the summary and metadata.yaml)."""
    if path is not None:
        try:
            os.unlink(path)
        except OSError:
            pass


def _qos_time(duration) -> QosTime:
    ns = int(duration.nanoseconds)
    if ns >= INFINITE_NS:  # RMW_DURATION_INFINITE, written by rosbag2 as 9223372036 s 854775807 ns
        ns = INFINITE_NS
    return QosTime(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def bag_qos(profile) -> Qos:
    """A QoS profile as discovered for a publisher (rclpy's QoSProfile: policies with a
    ``name``, durations with ``nanoseconds``) in the rosbags metadata form."""
    return Qos(
        history=QosHistory[profile.history.name],
        depth=int(profile.depth),
        reliability=QosReliability[profile.reliability.name],
        durability=QosDurability[profile.durability.name],
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness[profile.liveliness.name],
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )
