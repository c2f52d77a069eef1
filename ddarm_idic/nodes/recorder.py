"""`recorder`: records topics into a rosbag2 bag (MCAP or sqlite3) with rosbags, bytes as received.

What it writes is what ``ros2 bag record`` on Jazzy writes: metadata version 9, the message
definition and RIHS01 hash of each topic (Jazzy typestore), the QoS profiles its publishers
offer, and per message the serialized CDR bytes untouched (header stamps kept) with the
receive time on the node's clock as the bag timestamp (sim time with ``use_sim_time``).

Throughput design (25 kHz JointState + WrenchStamped, see docs/recording.md):

* ``raw=True`` subscriptions, never deserialized.
* No executor callback per message.  The subscriptions are in a callback group no
  executor runs (:class:`DrainedCallbackGroup`); a drain thread waits on them with one
  wait set and takes every queued message of every topic per wake-up ("take until
  empty"), then writes the batch.  The main thread spins the node for everything else
  (parameters, the /clock time source).
* Deep RELIABLE queues (``history``/``queue_depth``): the DDS reader buffers while the
  drain thread writes.
* MCAP: a batch of one topic is written with one call (:class:`McapBatchWriter`: the bytes
  and the counters of rosbags' ``Writer.write``, message by message, checked by a test),
  not one rosbags call per message.

Drops are counted from the DDS publication sequence numbers rmw returns with each taken
message (:class:`ddarm_idic.bag.files.SequenceTracker`): a gap is a message that was
published but never taken (overwritten in a full KEEP_LAST queue, or lost).  The summary
at shutdown is logged and stored in the bag's ``custom_data`` (key ``ddarm_idic.recorder``).

SIGINT/SIGTERM: the node's own handlers (rclpy's are not installed: they would shut the
context down and raise KeyboardInterrupt at any point) ask the drain thread to stop; it
takes what is still queued (at most ``FINAL_DRAIN_S`` s), then closes the bag (chunk
index, summary, metadata.yaml), so a bag cut short is complete.  A second signal gets
the default behaviour (a second Ctrl-C raises KeyboardInterrupt in the main thread; the
drain thread still finishes the bag before the process exits).
"""

from __future__ import annotations

import faulthandler
import importlib
import json
import os
import signal
import struct
import sys
import threading
import time
from contextlib import ExitStack
from dataclasses import dataclass, field

import rclpy
from rcl_interfaces.msg import IntegerRange, FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import CallbackGroup
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.guard_condition import GuardCondition
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Writer

from ddarm_idic.ros.parameters import declare_use_sim_time, report_unknown_overrides
from ddarm_idic.ros.rclpy_internal import SubscriptionWaitSet, serialized_taker
from ddarm_idic.bag.files import (
    BAG_VERSION,
    STORAGE_PLUGINS,
    BagPathError,
    SequenceTracker,
    UnknownTypeError,
    check_output_path,
    default_bag_path,
    message_definition,
    storage_plugin,
)

DEFAULT_TOPICS = [
    "/joint_states",
    "/ft_sensor/wrench",
    "/effort_controller/commands",
    "/idic/command",
    "/idic/reference",
    "/idic/task_error",
    "/idic/null_velocity",
    "/idic/null_velocity_reference",
    "/idic/manipulability",
    "/idic/contact_force",
    "/clock",
]

#: Types and durability of the package's topics (docs/interfaces.md).  These are subscribed
#: at start, before any publisher exists, so the recorder started first by bringup matches
#: the simulator as early as the controller does and misses none of its first steps; the
#: controller's record topics are TRANSIENT_LOCAL (its last 4 s replayed on match), so a
#: recorder its discovery matched after the first ticks still has them.  Other topics are
#: subscribed when the graph shows a publisher, with QoS adapted to it.
CONTRACT_TOPICS = {
    "/joint_states": ("sensor_msgs/msg/JointState", DurabilityPolicy.VOLATILE),
    "/ft_sensor/wrench": ("geometry_msgs/msg/WrenchStamped", DurabilityPolicy.VOLATILE),
    "/effort_controller/commands": ("std_msgs/msg/Float64MultiArray", DurabilityPolicy.VOLATILE),
    "/idic/reference": ("trajectory_msgs/msg/MultiDOFJointTrajectory", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/task_error": ("geometry_msgs/msg/Vector3Stamped", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/null_velocity": ("std_msgs/msg/Float64MultiArray", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/null_velocity_reference": ("std_msgs/msg/Float64MultiArray", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/manipulability": ("std_msgs/msg/Float64", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/contact_force": ("geometry_msgs/msg/WrenchStamped", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic/orientation_error": ("geometry_msgs/msg/Vector3Stamped", DurabilityPolicy.TRANSIENT_LOCAL),  # pose tasks
    "/idic/command": ("sensor_msgs/msg/JointState", DurabilityPolicy.TRANSIENT_LOCAL),
    "/idic_controller/status": ("diagnostic_msgs/msg/DiagnosticStatus", DurabilityPolicy.TRANSIENT_LOCAL),
    "/clock": ("rosgraph_msgs/msg/Clock", DurabilityPolicy.VOLATILE),
}

HISTORIES = ("keep_last", "keep_all")
WAIT_TIMEOUT_NS = 100_000_000  # drain thread wake-up at least every 0.1 s (discovery, reports)
#: s of wall time a drain round lasts at least: the queues fill meanwhile, so that a round takes
#: batches of tens to hundreds of messages, not one message per wake-up (whose wait set, clock
#: and per-topic overhead would cost more than the message); the DDS readers buffer meanwhile
ROUND_PERIOD_S = 0.005
FINAL_DRAIN_S = 5.0  # s of wall time the final drain may take after a stop request
#: s of wall time between sqlite3 commits: rosbags keeps one transaction open until close, so a
#: full disk or a SIGKILL would otherwise lose the whole recording, not only its last second.
CHECKPOINT_PERIOD_S = 1.0
#: Bytes kept free in the bag folder (a placeholder file, deleted before the bag is closed), so
#: that on a disk that fills up the last chunk, the summary and metadata.yaml still fit.
RESERVE_BYTES = 2 * 1024 * 1024
#: sqlite3: bytes of messages written since the last commit that make a commit before
#: CHECKPOINT_PERIOD_S is up (a full disk then loses at most this much: a whole second at 25 kHz
#: was more than a small disk held, and its failed commit took the topics' definitions with it)
CHECKPOINT_BYTES = RESERVE_BYTES // 2
RESERVE_NAME = ".ddarm_idic_reserve"
INFINITE_NS = 2**63 - 1


class StartupError(RuntimeError):
    """A parameter or output-path problem at start: printed, exit code 1."""


#: MCAP Message record (opcode 0x05): opcode, record length, channel id, sequence, log time,
#: publish time; then the data (rosbags' McapWriter.write writes the same fields).
_MCAP_MESSAGE = struct.Struct("<BQHIQQ")
_MCAP_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record length without the data


class McapBatchWriter:
    """Writes a batch of one connection's messages into an open rosbags MCAP ``Writer``.

    Byte for byte and counter for counter what ``Writer.write`` called per message does
    (rosbags 0.11: a Message record per message in the pending chunk, chunk closed after the
    message that takes it past 1 MiB, message index, channel and bag counts, start and end
    times), with one ``write`` of the joined records per batch instead of a dozen Python calls
    per message.  :meth:`for_writer` returns None where it does not apply (sqlite3 storage,
    per-message compression, a rosbags without those internals): then ``Writer.write``.
    """

    CHUNK_LIMIT = 2**20  # rosbags' McapWriter closes the chunk once it is larger

    def __init__(self, writer):
        self.writer = writer
        self.storage = writer.storage

    @classmethod
    def for_writer(cls, writer):
        storage = getattr(writer, "storage", None)
        chunk = getattr(storage, "chunk", None)
        mode = getattr(writer, "compression_mode", None)
        required = all(hasattr(storage, a) for a in (
            "close_chunk", "channel_stats", "message_start_time", "message_end_time"))
        if (type(storage).__name__ != "McapWriter" or not required or chunk is None
                or getattr(mode, "name", "") == "MESSAGE"
                or not all(hasattr(writer, a) for a in ("counts", "min_timestamp", "max_timestamp"))):
            return None
        return cls(writer)

    def write(self, connection, batch):
        """Write ``batch``, a list of (timestamp ns, serialized bytes), on ``connection``."""
        writer, storage = self.writer, self.storage
        if connection not in writer.connections:
            raise ValueError(f"unknown connection {connection!r}")
        cid = connection.id
        pack = _MCAP_MESSAGE.pack
        fixed = _MCAP_MESSAGE_FIXED
        limit = self.CHUNK_LIMIT
        i, count = 0, len(batch)
        while i < count:
            chunk = storage.chunk
            bio = chunk.bio
            position = bio.tell()
            index = chunk.msgs[cid]
            parts = []
            first = i
            lo, hi = chunk.message_start_time, chunk.message_end_time
            while i < count:
                stamp, data = batch[i]
                i += 1
                index.append((stamp, position))
                length = fixed + len(data)
                parts.append(pack(0x05, length, cid, 0, stamp, stamp))
                parts.append(data)
                position += 9 + length
                if stamp < lo:
                    lo = stamp
                if stamp > hi:
                    hi = stamp
                if position > limit:
                    break
            bio.write(b"".join(parts))
            written = i - first
            chunk.message_start_time, chunk.message_end_time = lo, hi
            storage.message_start_time = min(storage.message_start_time, lo)
            storage.message_end_time = max(storage.message_end_time, hi)
            storage.channel_stats[cid] += written
            writer.counts[cid] += written
            writer.min_timestamp = min(writer.min_timestamp, lo)
            writer.max_timestamp = max(writer.max_timestamp, hi)
            if position > limit:
                storage.close_chunk()


class DrainedCallbackGroup(CallbackGroup):
    """A callback group no executor executes: its subscriptions are taken by the drain thread.

    The executor leaves entities whose group cannot execute out of its wait set, so the
    messages stay queued for :meth:`BagRecorder._drain`.
    """

    def can_execute(self, entity) -> bool:
        return False

    def beginning_execution(self, entity) -> bool:
        return False

    def ending_execution(self, entity) -> None:
        pass


def import_message_type(msgtype: str):
    """The rclpy message class of ``pkg/msg/Name``."""
    package, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def _qos_time(duration) -> QosTime:
    ns = int(duration.nanoseconds)
    if ns >= INFINITE_NS:  # RMW_DURATION_INFINITE, written by rosbag2 as 9223372036 s 854775807 ns
        ns = INFINITE_NS
    return QosTime(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def bag_qos(profile: QoSProfile) -> Qos:
    """An rclpy QoS profile (as discovered for a publisher) in the rosbags metadata form."""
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


def subscription_qos(history: str, depth: int, reliable: bool, transient_local: bool) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if history == "keep_all" else HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE,
    )


def adapted_qos_flags(offered) -> tuple[bool, bool]:
    """(reliable, transient_local) a subscription can request from all ``offered`` profiles.

    As rosbag2 does: RELIABLE only if every publisher offers it, TRANSIENT_LOCAL only if
    every publisher offers it (a request above an offer matches nothing).
    """
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    transient = bool(offered) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return reliable, transient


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

    def summary(self) -> dict:
        return {
            "type": self.msgtype,
            "received": self.received,
            "written": self.written,
            "lost": self.sequence.lost,
            "before_first": self.sequence.missed_at_start,
            "publishers_seen": len(self.sequence.streams),
        }


class BagRecorder(Node):
    """Records ``topics`` into the bag ``output``; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__("recorder", **kwargs)
        declare_use_sim_time(self, True)  # bag timestamps on the simulator's clock
        self._declare_parameters()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set)
        report_unknown_overrides(self)
        output = self.get_parameter("output").value
        try:
            self.bag_path = check_output_path(output if output else default_bag_path())
        except BagPathError as exc:
            raise StartupError(str(exc)) from None
        self.storage = self.get_parameter("storage").value
        self.history = self.get_parameter("history").value
        self.queue_depth = self.get_parameter("queue_depth").value
        self.max_batch = self.get_parameter("max_batch").value
        self.discovery_period = self.get_parameter("discovery_period").value
        self.report_period = self.get_parameter("report_period").value
        self.topics = {name: None for name in self.get_parameter("topics").value}
        self._group = DrainedCallbackGroup()
        self._wake = GuardCondition(callback=None, callback_group=None)
        self._stop = threading.Event()
        self._subscriptions_changed = True
        self.done = Future()
        self.writer = None
        self._batch_writer = None  # McapBatchWriter of the open MCAP writer, None: Writer.write
        self._uncommitted = 0  # sqlite3: message bytes written since the last commit
        self.error = None
        self._busy = 0.0  # s the drain thread spent taking and writing (throughput figure)
        self._first_take = self._last_take = None  # perf_counter of the first / last batch
        self._opened = threading.Event()
        self._thread = threading.Thread(target=self._run, name="recorder-drain")

    # ------------------------------------------------------------------ parameters

    def _declare_parameters(self):
        ro = dict(read_only=True)
        self.declare_parameter(
            "output", "",
            ParameterDescriptor(description="bag folder to create (never overwritten); empty: "
                                "rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory", **ro))
        self.declare_parameter(
            "storage", "mcap",
            ParameterDescriptor(description="storage plugin", additional_constraints="mcap | sqlite3", **ro))
        self.declare_parameter(
            "topics", DEFAULT_TOPICS,
            ParameterDescriptor(description="topics to record (absolute names)", **ro))
        self.declare_parameter(
            "history", "keep_last",
            ParameterDescriptor(description="subscription history: keep_last (queue_depth deep, the "
                                "publisher never waits) | keep_all (no loss, the publisher blocks "
                                "when the recorder lags)", additional_constraints="keep_last | keep_all", **ro))
        self.declare_parameter(
            "queue_depth", 100000,
            ParameterDescriptor(description="KEEP_LAST depth of each subscription (messages)",
                                integer_range=[IntegerRange(from_value=1, to_value=10_000_000, step=1)], **ro))
        self.declare_parameter(
            "max_batch", 5000,
            ParameterDescriptor(description="most messages taken from one topic per drain round",
                                integer_range=[IntegerRange(from_value=1, to_value=1_000_000, step=1)], **ro))
        self.declare_parameter(
            "discovery_period", 0.5,
            ParameterDescriptor(description="s of wall time between looks at the graph for topics "
                                "still without subscription",
                                floating_point_range=[FloatingPointRange(from_value=0.05, to_value=60.0, step=0.0)],
                                **ro))
        self.declare_parameter(
            "report_period", 0.0,
            ParameterDescriptor(description="s of wall time between progress lines (counts); 0: none",
                                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=3600.0, step=0.0)]))
        storage = self.get_parameter("storage").value
        if storage not in STORAGE_PLUGINS:
            raise StartupError(f"parameter 'storage' must be one of {sorted(STORAGE_PLUGINS)}, got '{storage}'")
        history = self.get_parameter("history").value
        if history not in HISTORIES:
            raise StartupError(f"parameter 'history' must be one of {list(HISTORIES)}, got '{history}'")
        topics = self.get_parameter("topics").value
        bad = [t for t in topics if not t.startswith("/")]
        if not topics or bad:
            raise StartupError(f"parameter 'topics' must be a non-empty list of absolute names, bad: {bad}")

    def _on_set_parameters(self, params):
        result = SetParametersResult(successful=True)
        for p in params:
            if p.name == "report_period" and not (p.value == 0.0 or p.value >= 0.1):
                return SetParametersResult(successful=False, reason="report_period must be 0 or >= 0.1 s")
        return result

    def _after_set(self, params):
        for p in params:
            if p.name == "report_period":
                self.report_period = p.value

    # ------------------------------------------------------------------ life cycle

    def start(self, timeout: float = 10.0):
        """Open the bag (in the drain thread, which owns the writer) and start recording."""
        for name in self.topics:
            if name in CONTRACT_TOPICS:
                msgtype, durability = CONTRACT_TOPICS[name]
                self._subscribe(name, msgtype, True, durability == DurabilityPolicy.TRANSIENT_LOCAL)
        self._thread.start()
        self._opened.wait(timeout)
        if self.error:
            raise StartupError(self.error)
        self.get_logger().info(
            f"recording {len(self.topics)} topics into {self.bag_path} ({self.storage}, "
            f"{self.history} depth {self.queue_depth})")

    def request_stop(self, *_signal_args):
        """Signal handler: stop recording; the next signal gets the default behaviour."""
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        self._stop.set()
        self._wake.trigger()

    def stop(self, timeout: float | None = None):
        """Stop recording: final drain, close the bag, log the summary. Idempotent."""
        self._stop.set()
        try:
            self._wake.trigger()
        except Exception:  # the context may already be shut down; the thread polls the flag
            pass
        if self._thread.is_alive():
            self._thread.join(timeout)

    def _run(self):
        try:
            writer = Writer(self.bag_path, version=BAG_VERSION, storage_plugin=storage_plugin(self.storage))
            writer.open()
        except Exception as exc:
            self.error = f"cannot create bag '{self.bag_path}': {exc}"
            self._opened.set()
            self._finish()
            return
        self.writer = writer
        self._batch_writer = McapBatchWriter.for_writer(writer)
        try:
            self._reserve = self.bag_path / RESERVE_NAME
            with open(self._reserve, "wb") as f:
                f.write(b"\0" * RESERVE_BYTES)
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            self.error = f"cannot create bag '{self.bag_path}': no room for the close reserve: {exc}"
            self._release_reserve()
            self._opened.set()
            self._finish()
            return
        self._opened.set()
        try:
            self._drain()
        except Exception as exc:  # disk full, ...: keep what was written
            self.error = f"recording stopped: {type(exc).__name__}: {exc}"
            self.get_logger().error(self.error)
        finally:
            self._release_reserve()  # room for the last chunk, the summary and metadata.yaml
            try:
                self._close()
            except Exception as exc:
                self.error = self.error or f"closing the bag failed: {type(exc).__name__}: {exc}"
                print(f"recorder: {self.error}", file=sys.stderr, flush=True)
            finally:
                self._finish()  # the main thread waits for this, whatever happened

    def _release_reserve(self):
        reserve, self._reserve = getattr(self, "_reserve", None), None
        if reserve is not None:
            try:
                os.unlink(reserve)
            except OSError:
                pass

    def _finish(self):
        if not self.done.done():
            self.done.set_result(self.error)
        # wake the spinning main thread so it sees the finished future
        try:
            self._wake.trigger()
        except Exception:
            pass

    # ------------------------------------------------------------------ subscriptions

    def _subscribe(self, name, msgtype, reliable, transient_local):
        try:
            cls = import_message_type(msgtype)
            message_definition(msgtype)  # refuse early what cannot be written with a definition
        except (ImportError, AttributeError, ValueError, UnknownTypeError) as exc:
            self.get_logger().error(f"not recording '{name}' ({msgtype}): {exc}")
            self.topics[name] = False
            return
        record = self.topics.get(name) or TopicRecord(name, msgtype, reliable, transient_local)
        if record.subscription is not None:
            self.destroy_subscription(record.subscription)
        record.reliable, record.transient_local = reliable, transient_local
        record.subscription = self.create_subscription(
            cls, name, lambda _msg: None,
            subscription_qos(self.history, self.queue_depth, reliable, transient_local),
            callback_group=self._group, raw=True,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False),
        )
        self.topics[name] = record
        self._subscriptions_changed = True

    def _discover(self):
        """Subscribe topics that now have publishers; re-subscribe if our QoS cannot match them."""
        graph = None
        for name, record in list(self.topics.items()):
            if record is False:
                continue
            if record is not None and record.received:
                continue
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(name)]
            if not offered:
                continue
            reliable, transient = adapted_qos_flags(offered)
            if record is None:
                if graph is None:
                    graph = dict(self.get_topic_names_and_types())
                types = graph.get(name, [])
                if not types:
                    continue
                if len(types) > 1:
                    self.get_logger().warning(f"'{name}' has several types {types}; recording {types[0]}")
                self._subscribe(name, types[0], reliable, transient)
            elif (record.reliable and not reliable) or (record.transient_local and not transient):
                self.get_logger().warning(
                    f"'{name}': publishers offer {'best effort' if not reliable else 'reliable'}, "
                    f"{'transient local' if transient else 'volatile'}; subscribing to match them")
                self._subscribe(name, record.msgtype, reliable and record.reliable,
                                transient and record.transient_local)

    def _connection(self, record: TopicRecord):
        """Bag connection of ``record``, created on its first message with the offered QoS."""
        infos = self.get_publishers_info_by_topic(record.name)
        msgdef, rihs01 = message_definition(record.msgtype)
        for info in infos:
            published_hash = str(info.topic_type_hash)
            if published_hash.startswith("RIHS01_") and published_hash != rihs01:
                self.get_logger().warning(
                    f"'{record.name}': publisher type hash {published_hash} differs from the Jazzy "
                    f"definition {rihs01} written into the bag")
        record.connection = self.writer.add_connection(
            record.name, record.msgtype, msgdef=msgdef, rihs01=rihs01,
            offered_qos_profiles=[bag_qos(i.qos_profile) for i in infos],
        )
        self._checkpoint()  # sqlite3: the topic and its definition are durable before any message
        return record.connection

    # ------------------------------------------------------------------ hot path

    def _drain(self):
        context = self.context
        clock = self.get_clock()
        next_discovery = next_report = time.monotonic()
        next_checkpoint = next_discovery + CHECKPOINT_PERIOD_S
        round_start = next_discovery
        with ExitStack() as stack:
            wait_set = None
            while True:
                if self._subscriptions_changed:
                    stack.close()
                    records = [r for r in self.topics.values() if r]
                    # the wait set keeps the subscriptions alive while the takers use them
                    wait_set = stack.enter_context(SubscriptionWaitSet(
                        context, [r.subscription for r in records], [self._wake]))
                    takers = [serialized_taker(r.subscription) for r in records]
                    self._subscriptions_changed = False
                wait_set.wait(WAIT_TIMEOUT_NS)
                stopping = self._stop.is_set() or not context.ok()
                if not stopping:
                    rest = round_start + ROUND_PERIOD_S - time.monotonic()
                    if rest > 0.0:
                        self._stop.wait(rest)  # a stop request ends it early
                round_start = time.monotonic()
                self._take_round(records, takers, clock,
                                 until=time.monotonic() + FINAL_DRAIN_S if stopping else None)
                if stopping:
                    return
                now = time.monotonic()
                if now >= next_checkpoint or self._uncommitted >= CHECKPOINT_BYTES:
                    self._checkpoint()
                    next_checkpoint = now + CHECKPOINT_PERIOD_S
                if now >= next_discovery:
                    self._discover()
                    next_discovery = now + self.discovery_period
                if self.report_period > 0.0 and now >= next_report:
                    if now > next_report:  # not on the first round
                        self._log_counts("recording")
                    next_report = now + self.report_period

    def _checkpoint(self):
        """Make what was written so far durable (sqlite3: commit; raises on a full disk)."""
        conn = getattr(getattr(self.writer, "storage", None), "conn", None)
        if conn is not None and conn.in_transaction:
            conn.commit()
        self._uncommitted = 0

    def _take_round(self, records, takers, clock, until=None):
        """Take up to ``max_batch`` queued messages per topic and write them.

        With ``until`` (a time.monotonic() deadline) repeat until the queues are empty.

        The bag timestamp is the receive time on the node clock: with sim time the clock
        read once per round (sim time advances only with /clock), else the rmw receive
        time of each message (system time, which is then the node's ROS time).
        """
        sim_time = clock.ros_time_is_active
        started = time.perf_counter()
        while True:
            round_now = clock.now().nanoseconds
            took = 0
            for record, take in zip(records, takers):
                batch = []
                seq_add = record.sequence.add
                for _ in range(self.max_batch):
                    taken = take()
                    if taken is None:
                        break
                    data, info = taken
                    seq_add(info.get("publication_sequence_number"))
                    stamp = round_now if sim_time else (info.get("received_timestamp") or round_now)
                    batch.append((stamp, data))
                if not batch:
                    continue
                record.received += len(batch)
                took += len(batch)
                connection = record.connection or self._connection(record)
                if self._batch_writer is not None:
                    self._batch_writer.write(connection, batch)
                else:
                    write = self.writer.write
                    for stamp, data in batch:
                        write(connection, stamp, data)
                        self._uncommitted += len(data)
                record.written += len(batch)
            if took:
                now = time.perf_counter()
                self._busy += now - started
                if self._first_take is None:
                    self._first_take = started
                self._last_take = started = now
            if until is None or not took or time.monotonic() > until:
                return

    # ------------------------------------------------------------------ shutdown

    def summary(self) -> dict:
        topics = {name: r.summary() for name, r in self.topics.items() if r}
        return {
            "bag": str(self.bag_path),
            "storage": self.storage,
            "history": self.history,
            "queue_depth": self.queue_depth,
            "topics": topics,
            "not_recorded": sorted(n for n, r in self.topics.items() if not r or not r.received),
            "received": sum(t["received"] for t in topics.values()),
            "written": sum(t["written"] for t in topics.values()),
            "lost": sum(t["lost"] for t in topics.values()),
            "busy_seconds": round(self._busy, 3),
            "active_seconds": round(self._last_take - self._first_take, 3) if self._first_take else 0.0,
        }

    def _close(self):
        writer, self.writer = self.writer, None
        if writer is None:
            return
        summary = self.summary()
        writer.set_custom_data("ddarm_idic.recorder", json.dumps(summary, sort_keys=True))
        writer.close()
        self._log_counts("recorded", summary)

    def _log_counts(self, verb, summary=None):
        summary = summary or self.summary()
        lines = [f"{verb} {summary['written']} messages into {summary['bag']}:"]
        for name, t in summary["topics"].items():
            lines.append(
                f"  {name}: received {t['received']}, written {t['written']}, lost {t['lost']}"
                + (f", {t['before_first']} published before the first recorded one"
                   if t["before_first"] else ""))
        if summary["not_recorded"]:
            lines.append(f"  no messages: {', '.join(summary['not_recorded'])}")
        if summary["busy_seconds"] > 0:
            lines.append(f"  {summary['written'] / summary['busy_seconds']:.0f} msgs/s while busy "
                         f"({summary['busy_seconds']:.2f} s taking and writing in "
                         f"{summary['active_seconds']:.2f} s from the first to the last message)")
        self._say("info", "\n".join(lines))
        if summary["lost"] or summary["written"] != summary["received"]:
            self._say("warning", 
                f"{summary['lost']} messages lost (publication sequence gaps), "
                f"{summary['received'] - summary['written']} received but not written: "
                "raise queue_depth or use history keep_all")

    def _say(self, level, text):
        """Log ``text`` at ``level`` (info | warning).

        rclpy fixes the severity per call site, hence one call per level.
        """
        logger = self.get_logger()
        if level == "warning":
            logger.warning(text)
        else:
            logger.info(text)


def main(args=None) -> int:
    # rclpy's signal handlers are replaced by BagRecorder.request_stop (module docstring).
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # `kill -USR1`: stacks to stderr
    recorder = None
    code = 0
    try:
        recorder = BagRecorder()
        recorder.start()
        signal.signal(signal.SIGINT, recorder.request_stop)
        signal.signal(signal.SIGTERM, recorder.request_stop)
        # Not the EventsExecutor: it would take events of the drained subscriptions too.
        executor = SingleThreadedExecutor()
        executor.add_node(recorder)
        # Short spins: Python runs the signal handlers between them.
        while rclpy.ok() and not recorder.done.done():
            executor.spin_once(timeout_sec=0.1)
        if recorder.error:
            code = 1
    except StartupError as exc:
        print(f"recorder: {exc}", file=sys.stderr)
        code = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if recorder is not None:
            recorder.stop()
            if recorder.error:
                code = 1
            recorder.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
