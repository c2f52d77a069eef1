"""Serialized messages handed to the recorder inside one process, without DDS (docs/recording.md,
"In-process recording"). ROS-free.

The simulator's 25 kHz loop appends a copy of each message's CDR bytes and its stamp to a
:class:`MessageFeed`; the recorder's drain thread takes what has accumulated once per round and
writes it. The messages of a feed have one size (the simulator patches fixed-size templates in
place), so a feed is one bytearray of messages back to back and a list of stamps: a step costs
two appends, and the writer takes a round's messages as one block. One producer thread, one
consumer thread, no lock: under the GIL each operation used here (extend, append, copy of a
prefix, delete of a prefix) is atomic, the producer appends the bytes before the stamp and the
consumer takes as many messages as it counted stamps, then removes exactly those. Nothing is
dropped: the feed grows while the drain thread lags (a second of sim time is ≈ 5 MB).
"""

from __future__ import annotations


class MessageFeed:
    """The messages of one topic, ``size`` bytes each: stamps (ns) and the bytes, oldest first."""

    __slots__ = ("topic", "msgtype", "size", "_stamps", "_data")

    def __init__(self, topic: str, msgtype: str, size: int):
        if size <= 0:
            raise ValueError(f"{topic}: message size must be positive, got {size}")
        self.topic, self.msgtype, self.size = topic, msgtype, size
        self._stamps: list = []
        self._data = bytearray()

    def put(self, stamp_ns: int, data) -> None:
        """Hand over a copy of ``data`` (``size`` bytes: bytes, bytearray, memoryview)."""
        if len(data) != self.size:
            raise ValueError(f"{self.topic}: a message of {len(data)} bytes in a feed of "
                             f"{self.size}-byte messages")
        self._data += data
        self._stamps.append(stamp_ns)

    def appenders(self):
        """(extend, append) for a hot loop that checked the size once: ``extend(data)`` copies
        the message's bytes, then ``append(stamp_ns)`` its stamp, in that order (what
        :meth:`put` does)."""
        return self._data.extend, self._stamps.append

    def take(self) -> tuple[list, bytearray]:
        """(stamps, the messages' bytes back to back: a new bytearray) of everything not taken
        yet."""
        stamps = self._stamps
        n = len(stamps)
        if not n:
            return [], bytearray()
        taken = stamps[:n]
        del stamps[:n]  # stamps appended meanwhile stay
        end = n * self.size
        data = self._data[:end]  # a copy (never a view: the producer resizes the bytearray)
        del self._data[:end]
        return taken, data

    def __len__(self) -> int:
        return len(self._stamps)
