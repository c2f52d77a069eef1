"""`recorder`: records topics into a rosbag2 bag (MCAP or sqlite3) with rosbags, bytes as received.

It writes what ``ros2 bag record`` on Jazzy writes (metadata version 9, message definitions and
RIHS01 hashes, the offered QoS), each message's CDR bytes untouched with its receive time on the
node's clock.  No executor callback per message: the subscriptions are raw, in a callback group
no executor runs; a drain thread (``ddarm_idic/ros/recorder_drain.py``) takes every queued message
of every topic per round and writes the batch.  Drops are counted from the publication sequence
numbers and the counts publishers report; a stop request (SIGINT, SIGTERM) drains what is queued
and closes the bag.  Design, parameters and figures:
docs/recording.md (parameters: ``ddarm_idic/contract/recorder.py``).
"""

from __future__ import annotations

import faulthandler
import signal
import sys
import threading
import time

import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.guard_condition import GuardCondition
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from ddarm_idic.bag.files import (
    BagPathError,
    UnknownTypeError,
    check_output_path,
    default_bag_path,
    message_definition,
)
from ddarm_idic.bag.recording import (
    TopicRecord, bag_qos, publication_counts, recording_summary, summary_text,
)
from ddarm_idic.bag.sink import CHECKPOINT_PERIOD_S, BagSink
from ddarm_idic.contract import topics as T
from ddarm_idic.contract.recorder import NODE_NAME, RECORDER_PARAMETERS
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros import qos as Q
from ddarm_idic.ros.executors import DrainedCallbackGroup
from ddarm_idic.ros.rclpy_internal import take
from ddarm_idic.ros.recorder_drain import Drain


class BagRecorder(Node):
    """Records ``topics`` into the bag ``output``; see the module docstring.

    Composed into another node's process (the simulator's ``record``, docs/recording.md,
    "In-process recording"): ``feeds`` are :class:`~ddarm_idic.bag.step_feed.MessageFeed` of
    topics that process hands over itself (recorded from the feed with its stamps, not
    subscribed); ``clock_ns``, a callable giving that process's sim time in ns, replaces the
    node's clock for the receive time of the subscribed topics; ``counts``, a callable giving
    (publisher name, {topic: messages published}) of that process, is read at the close like a
    report on /publication_counts."""

    def __init__(self, feeds=(), clock_ns=None, counts=None, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        P.declare_use_sim_time(self, True)  # bag timestamps on the simulator's clock
        v = P.declare_specs(self, RECORDER_PARAMETERS)
        validation = P.ParameterValidation.for_specs(self, RECORDER_PARAMETERS,
                                                     on_applied=self._after_set)
        validation.validate_current()
        P.report_unknown_overrides(self)
        try:
            self.bag_path = check_output_path(v["output"] if v["output"] else default_bag_path())
        except BagPathError as exc:
            raise P.StartupError(str(exc)) from None
        self.storage, self.history = v["storage"], v["history"]
        self.queue_depth, self.max_batch = v["queue_depth"], v["max_batch"]
        self.discovery_period, self.report_period = v["discovery_period"], v["report_period"]
        self.topics = {name: None for name in v["topics"]}
        for feed in feeds:
            record = TopicRecord(feed.topic, feed.msgtype, True, False)
            record.feed = feed
            self.topics[feed.topic] = record
        #: keep the summary for :meth:`log_deferred` instead of logging it: the host process is
        #: shutting down (a Ctrl-C of the simulator hosting an in-process recording shuts its
        #: context down, and this node's logger would try /rosout on it)
        self.defer_summary = False
        self._deferred = []
        self._group = DrainedCallbackGroup()
        self._wake = GuardCondition(callback=None, callback_group=None)
        self._stop = threading.Event()
        clock = self.get_clock()
        self._drain = Drain(
            self.context, self.topics, self.max_batch,
            clock_ns or (lambda: clock.now().nanoseconds),
            lambda: clock_ns is not None or clock.ros_time_is_active, self._wake, self._stop)
        #: publisher name -> {topic: messages published}, from /publication_counts
        self.reports = {}
        self._counts = counts
        self._counts_sub = Q.subscription(self, T.PUBLICATION_COUNTS, self._on_counts,
                                          T.PUBLICATION_COUNTS_READER_QOS)
        self.done = Future()
        self.writer = None  # the BagSink while the bag is open
        self.error = None
        self._opened = threading.Event()
        self._thread = threading.Thread(target=self._run, name="recorder-drain")

    def _after_set(self, params):
        for p in params:
            if p.name == "report_period":
                self.report_period = p.value

    # ------------------------------------------------------------------ life cycle

    def start(self, timeout: float = 10.0):
        """Open the bag (in the drain thread, which owns the writer) and start recording.

        The package's topics are subscribed now, with their contract types and durability,
        before any publisher exists: a recorder started first matches the simulator as early as
        the controller does, and the controller's TRANSIENT_LOCAL record is replayed to it.
        Other topics are subscribed when the graph shows a publisher (:meth:`_discover`)."""
        for name, record in self.topics.items():
            topic = T.BY_NAME.get(name)
            if topic is not None and record is None:
                self._subscribe(name, topic.type, True, topic.qos.durability == "transient_local")
        self._thread.start()
        self._opened.wait(timeout)
        if self.error:
            raise P.StartupError(self.error)
        fed = [name for name, r in self.topics.items() if r and r.feed is not None]
        self.get_logger().info(
            f"recording {len(self.topics)} topics into {self.bag_path} ({self.storage}, "
            f"{self.history} depth {self.queue_depth})"
            + (f"; {', '.join(fed)} handed over in-process" if fed else ""))

    def subscription_of(self, name):
        """The subscription recording topic ``name``, or None (not subscribed, or fed)."""
        record = self.topics.get(name)
        return record.subscription if record else None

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
            self.writer = sink = BagSink(self.bag_path, self.storage)
        except Exception as exc:
            self.error = f"cannot create bag '{self.bag_path}': {exc}"
            self._opened.set()
            self._finish()
            return
        try:
            sink.reserve()
        except OSError as exc:
            self.error = (f"cannot create bag '{self.bag_path}': no room for the close reserve: "
                          f"{exc}")
            self._opened.set()
            self._finish()
            return
        self._opened.set()
        try:
            self._drain_rounds()
        except Exception as exc:  # disk full, ...: keep what was written
            self.error = f"recording stopped: {type(exc).__name__}: {exc}"
            self.get_logger().error(self.error)
        finally:
            sink.release_reserve()  # room for the last chunk, the summary and metadata.yaml
            try:
                self._close()
            except Exception as exc:
                self.error = self.error or f"closing the bag failed: {type(exc).__name__}: {exc}"
                print(f"recorder: {self.error}", file=sys.stderr, flush=True)
            finally:
                self._finish()  # the main thread waits for this, whatever happened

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
            cls = Q.message_class(msgtype)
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
            Q.profile(T.Qos("reliable" if reliable else "best_effort",
                            "transient_local" if transient_local else "volatile",
                            self.queue_depth, self.history)),
            callback_group=self._group, raw=True,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False),
        )
        self.topics[name] = record
        self._drain.changed = True

    def _discover(self):
        """Subscribe topics that now have publishers; re-subscribe if our QoS cannot match them."""
        graph = None
        for name, record in list(self.topics.items()):
            if record is False or (record is not None and record.feed is not None):
                continue
            if record is not None and record.received:
                continue
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(name)]
            if not offered:
                continue
            reliable, transient = Q.adapted_flags(offered)
            if record is None:
                if graph is None:
                    graph = dict(self.get_topic_names_and_types())
                types = graph.get(name, [])
                if not types:
                    continue
                if len(types) > 1:
                    self.get_logger().warning(
                        f"'{name}' has several types {types}; recording {types[0]}")
                self._subscribe(name, types[0], reliable, transient)
            elif (record.reliable and not reliable) or (record.transient_local and not transient):
                self.get_logger().warning(
                    f"'{name}': publishers offer {'best effort' if not reliable else 'reliable'}, "
                    f"{'transient local' if transient else 'volatile'}; subscribing to match them")
                self._subscribe(name, record.msgtype, reliable and record.reliable,
                                transient and record.transient_local)
            if self.topics.get(name):
                self.topics[name].publisher_seen = True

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
        return record.connection

    # ------------------------------------------------------------------ hot path

    def _drain_rounds(self):
        """Take and write until a stop request (ros/recorder_drain.py); between rounds the
        sqlite3 checkpoints, discovery and the progress lines."""
        next_discovery = next_report = time.monotonic()
        next_checkpoint = next_discovery + CHECKPOINT_PERIOD_S

        def between_rounds(now):
            nonlocal next_checkpoint, next_discovery, next_report
            if now >= next_checkpoint or self.writer.checkpoint_due():
                self.writer.checkpoint()
                next_checkpoint = now + CHECKPOINT_PERIOD_S
            if now >= next_discovery:
                self._discover()
                next_discovery = now + self.discovery_period
            if self.report_period > 0.0 and now >= next_report:
                if now > next_report:  # not on the first round
                    self._log_counts("recording")
                next_report = now + self.report_period

        self._drain.run(self._write, self._write_fed, between_rounds)

    def _write(self, record, batch):
        """Write ``batch``, a list of (bag timestamp ns, serialized bytes), on ``record``."""
        record.received += len(batch)
        self.writer.write(record.connection or self._connection(record), batch)
        record.written += len(batch)

    def _write_fed(self, record, stamps, data):
        """Write what ``record``'s feed gave: ``stamps`` and their messages back to back."""
        record.received += len(stamps)
        self.writer.write_fixed(record.connection or self._connection(record), stamps, data,
                                record.feed.size)
        record.written += len(stamps)

    # ------------------------------------------------------------------ shutdown

    def _on_counts(self, msg):
        """A publisher's report of what it published (the drop report's tail)."""
        counts, bad = publication_counts(msg.values)
        if bad:
            self.get_logger().warning(
                f"{T.PUBLICATION_COUNTS.name} from '{msg.name}': ignored {bad} (not a topic "
                "and a count)", throttle_duration_sec=5.0)
        self.reports[msg.name] = counts

    def _take_counts(self):
        """Reports queued but not yet handed to :meth:`_on_counts` by the executor (a publisher
        that reported just before the stop: the executor spins only every 0.1 s)."""
        while (taken := take(self._counts_sub, raw=False)) is not None:
            self._on_counts(taken[0])

    def summary(self) -> dict:
        for name, record in self.topics.items():  # a publisher since the last discovery pass
            if record and not record.received and not record.publisher_seen:
                try:
                    record.publisher_seen = self.count_publishers(name) > 0
                except Exception:  # the context is shutting down: the graph is gone
                    pass
        reports = dict(self.reports)
        if self._counts is not None:
            name, counts = self._counts()
            reports[name] = counts
        return recording_summary(self.bag_path, self.storage, self.history, self.queue_depth,
                                 self.topics, self._drain.busy, self._drain.first_take,
                                 self._drain.last_take, reports.values())

    def _close(self):
        writer, self.writer = self.writer, None
        if writer is None:
            return
        self._take_counts()
        summary = self.summary()
        writer.close(summary)
        self._log_counts("recorded", summary)

    def _log_counts(self, verb, summary=None):
        text, warning = summary_text(verb, summary or self.summary())
        if self.defer_summary:
            self._deferred.append((text, warning))
            return
        # rclpy fixes the severity per call site, hence one call per level
        self.get_logger().info(text)
        if warning:
            self.get_logger().warning(warning)

    def log_deferred(self):
        """Log the summary kept while ``defer_summary`` (call after destroy_node: the named
        logger then writes to the console only)."""
        logger = rclpy.logging.get_logger(NODE_NAME)
        for text, warning in self._deferred:
            logger.info(text)
            if warning:
                logger.warning(warning)
        self._deferred.clear()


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
    except P.StartupError as exc:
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
