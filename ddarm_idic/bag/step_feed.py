"""Serialized messages handed to the recorder inside one process, without DDS (docs/recording.md,
"In-process recording"). ROS-free.

The simulator's 25 kHz loop puts a copy of each message's CDR bytes with its stamp into a
:class:`MessageFeed`; the recorder's drain thread takes what has accumulated once per round and
writes it. One producer thread, one consumer thread, no lock: under the GIL each list operation
used here (append, slice, delete of a prefix) is atomic, the producer only appends at the end and
the consumer only removes the prefix it has read. Nothing is ever dropped: the feed grows while
the drain thread lags (50 000 messages per second of sim time are ≈ 6 MB).
"""

from __future__ import annotations


class MessageFeed:
    """The messages of one topic: (bag timestamp ns, serialized bytes), oldest first."""

    __slots__ = ("topic", "msgtype", "_pending")

    def __init__(self, topic: str, msgtype: str):
        self.topic, self.msgtype = topic, msgtype
        self._pending: list = []

    def put(self, stamp_ns: int, data) -> None:
        """Hand over a copy of ``data`` (bytes, bytearray or memoryview) stamped ``stamp_ns``."""
        self._pending.append((stamp_ns, bytes(data)))

    def appender(self):
        """The feed's own ``append`` for a hot loop: call it with (stamp ns, bytes) tuples (a
        copy of the bytes: a buffer patched in place would change under the recorder)."""
        return self._pending.append

    def take(self) -> list:
        """Every message put so far and not yet taken, as a list of (stamp ns, bytes)."""
        pending = self._pending
        n = len(pending)
        if not n:
            return []
        batch = pending[:n]
        del pending[:n]  # what the producer appended meanwhile stays
        return batch

    def __len__(self) -> int:
        return len(self._pending)
