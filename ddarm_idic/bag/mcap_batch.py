"""Writing a batch of one topic's messages into an open rosbags MCAP writer with one call.

The recorder's drain thread takes tens to hundreds of messages per topic and round
(docs/recording.md, "Throughput"); :class:`McapBatchWriter` writes them as rosbags'
``Writer.write`` would, message by message. ROS-free.
"""

from __future__ import annotations

import struct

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
        counters = all(hasattr(writer, a) for a in ("counts", "min_timestamp", "max_timestamp"))
        if (type(storage).__name__ != "McapWriter" or not required or chunk is None
                or getattr(mode, "name", "") == "MESSAGE" or not counters):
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
