"""Writing a batch of one topic's messages into an open rosbags MCAP writer with one call.

The recorder's drain thread takes tens to hundreds of messages per topic and round
(docs/recording.md, "Throughput"); :class:`McapBatchWriter` writes them as rosbags'
``Writer.write`` would, message by message. ROS-free.
"""

from __future__ import annotations

import array
import itertools
import struct
import sys
from collections import defaultdict
from functools import lru_cache
from io import BytesIO

import numpy as np

#: MCAP Message record (opcode 0x05): opcode, record length, channel id, sequence, log time,
#: publish time; then the data (rosbags' McapWriter.write writes the same fields).
_MCAP_MESSAGE = struct.Struct("<BQHIQQ")
_MCAP_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record length without the data
_RECORD_HEAD = 1 + 8  # opcode and record length


@lru_cache(maxsize=16)
def _message_records(size: int) -> np.dtype:
    """The packed Message records of ``size``-byte messages, as a numpy record type."""
    return np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"),
                     ("sequence", "<u4"), ("log_time", "<u8"), ("publish_time", "<u8"),
                     ("data", f"V{size}")])


def _uint64s(values) -> bytes:
    """Little-endian uint64 bytes of ``values`` (an iterable of ints)."""
    out = array.array("Q", values)
    if sys.byteorder != "little":
        out.byteswap()
    return out.tobytes()


class McapBatchWriter:
    """Writes a batch of one connection's messages into an open rosbags MCAP ``Writer``.

    Byte for byte and counter for counter what ``Writer.write`` called per message does
    (rosbags 0.11: a Message record per message in the pending chunk, chunk closed after the
    message that takes it past 1 MiB, message index, channel and bag counts, start and end
    times), with one ``write`` of the joined records per batch instead of a dozen Python calls
    per message, and the chunks it closes closed as rosbags' ``close_chunk`` does with the
    message index written in one piece.  :meth:`for_writer` returns None where it does not
    apply (sqlite3 storage, per-message compression, a rosbags without those internals):
    then ``Writer.write``.
    """

    CHUNK_LIMIT = 2**20  # rosbags' McapWriter closes the chunk once it is larger

    def __init__(self, writer):
        from rosbags.rosbag2 import storage_mcap

        self.writer = writer
        self.storage = writer.storage
        self._mcap = storage_mcap

    @classmethod
    def for_writer(cls, writer):
        storage = getattr(writer, "storage", None)
        chunk = getattr(storage, "chunk", None)
        mode = getattr(writer, "compression_mode", None)
        required = all(hasattr(storage, a) for a in (
            "close_chunk", "channel_stats", "message_start_time", "message_end_time", "bio",
            "chunks", "compression", "compressor"))
        counters = all(hasattr(writer, a) for a in ("counts", "min_timestamp", "max_timestamp"))
        try:
            from rosbags.rosbag2 import storage_mcap
        except ImportError:
            return None
        helpers = all(hasattr(storage_mcap, a) for a in (
            "PendingChunk", "write_record", "write_string", "write_uint16", "write_uint32",
            "write_uint64"))
        if (type(storage).__name__ != "McapWriter" or not required or chunk is None
                or getattr(mode, "name", "") == "MESSAGE" or not counters or not helpers):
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
                position += _RECORD_HEAD + length
                if stamp < lo:
                    lo = stamp
                if stamp > hi:
                    hi = stamp
                if position > limit:
                    break
            bio.write(b"".join(parts))
            self._account(cid, i - first, lo, hi)
            if position > limit:
                self._close_chunk()

    def write_fixed(self, connection, stamps, data, size: int):
        """Write ``len(stamps)`` messages of ``size`` bytes each, back to back in ``data``
        (bytes-like), with those timestamps (ns) on ``connection``: what :meth:`write` does
        with the pairs, its records built as one block."""
        writer, storage = self.writer, self.storage
        if connection not in writer.connections:
            raise ValueError(f"unknown connection {connection!r}")
        count = len(stamps)
        if len(data) != count * size:
            raise ValueError(f"{len(data)} bytes are not {count} messages of {size} bytes")
        cid = connection.id
        record = _RECORD_HEAD + _MCAP_MESSAGE_FIXED + size
        messages = np.frombuffer(data, dtype=f"V{size}") if count else None
        limit = self.CHUNK_LIMIT
        i = 0
        while i < count:
            chunk = storage.chunk
            position = chunk.bio.tell()
            # the messages up to the one that takes the chunk past the limit (that one included)
            n = min(count - i, max((limit - position) // record + 1, 1))
            part = stamps[i:i + n]
            records = np.empty(n, dtype=_message_records(size))
            records["opcode"] = 0x05
            records["length"] = _MCAP_MESSAGE_FIXED + size
            records["channel"] = cid
            records["sequence"] = 0
            records["log_time"] = part
            records["publish_time"] = records["log_time"]
            records["data"] = messages[i:i + n]
            chunk.bio.write(records.tobytes())
            chunk.msgs[cid].extend(zip(part, range(position, position + n * record, record)))
            lo, hi = min(part), max(part)
            self._account(cid, n, min(lo, chunk.message_start_time),
                          max(hi, chunk.message_end_time))
            i += n
            if position + n * record > limit:
                self._close_chunk()

    def _account(self, cid, written, lo, hi):
        """The counters and times of ``written`` messages on channel ``cid`` (chunk's lo, hi)."""
        writer, storage = self.writer, self.storage
        chunk = storage.chunk
        chunk.message_start_time, chunk.message_end_time = lo, hi
        storage.message_start_time = min(storage.message_start_time, lo)
        storage.message_end_time = max(storage.message_end_time, hi)
        storage.channel_stats[cid] += written
        writer.counts[cid] += written
        writer.min_timestamp = min(writer.min_timestamp, lo)
        writer.max_timestamp = max(writer.max_timestamp, hi)

    def _close_chunk(self):
        """rosbags' McapWriter.close_chunk (0.11), byte for byte, its message index loop (two
        Python calls per message) written as one block per channel."""
        m, storage = self._mcap, self.storage
        chunk = storage.chunk
        rec = BytesIO()
        m.write_uint64(rec, chunk.message_start_time)
        m.write_uint64(rec, chunk.message_end_time)
        m.write_uint64(rec, chunk.bio.tell())
        m.write_uint32(rec, 0)
        compressed = storage.compressor(chunk.bio.getvalue())
        m.write_string(rec, storage.compression)
        m.write_uint64(rec, len(compressed))
        rec.write(compressed)

        chunk_start = storage.bio.tell()
        m.write_record(storage.bio, 0x06, rec)
        chunk_end = storage.bio.tell()

        offsets = []
        for cid, msgs in chunk.msgs.items():
            offsets.append((cid, storage.bio.tell()))
            rec = BytesIO()
            m.write_uint16(rec, cid)
            m.write_uint32(rec, len(msgs) * 16)
            rec.write(_uint64s(itertools.chain.from_iterable(msgs)))
            m.write_record(storage.bio, 0x07, rec)

        rec = BytesIO()
        m.write_uint64(rec, chunk.message_start_time)
        m.write_uint64(rec, chunk.message_end_time)
        m.write_uint64(rec, chunk_start)
        m.write_uint64(rec, chunk_end - chunk_start)
        m.write_uint32(rec, len(offsets) * 10)
        for cid, offset in offsets:
            m.write_uint16(rec, cid)
            m.write_uint64(rec, offset)
        m.write_uint64(rec, storage.bio.tell() - chunk_end)
        m.write_string(rec, storage.compression)
        m.write_uint64(rec, len(compressed))
        m.write_uint64(rec, chunk.bio.tell())
        storage.chunks.append(rec)

        storage.chunk = m.PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))
