"""The open bag of a recording: rosbags' Writer (MCAP records written in batches by
:class:`~ddarm_idic.bag.mcap_batch.McapBatchWriter`), sqlite3 commits often enough that a full
disk or a SIGKILL loses little, and the room reserved for the close (docs/recording.md)."""

from __future__ import annotations

import json

from rosbags.rosbag2 import Writer

from .files import BAG_VERSION, storage_plugin
from .mcap_batch import McapBatchWriter
from .recording import RESERVE_BYTES, SUMMARY_KEY, make_reserve, release_reserve

#: s of wall time between sqlite3 commits: rosbags keeps one transaction open until close, so a
#: full disk or a SIGKILL would otherwise lose the whole recording, not only its last second.
CHECKPOINT_PERIOD_S = 1.0
#: sqlite3: bytes of messages written since the last commit that make a commit before
#: CHECKPOINT_PERIOD_S is up (a full disk then loses at most this much: a whole second at 25 kHz
#: was more than a small disk held, and its failed commit took the topics' definitions with it)
CHECKPOINT_BYTES = RESERVE_BYTES // 2


class BagSink:
    """``path`` opened as a bag of ``storage`` (raises what rosbags raises); :meth:`reserve`
    then keeps the close's room (raises OSError when there is none)."""

    def __init__(self, path, storage: str):
        writer = Writer(path, version=BAG_VERSION, storage_plugin=storage_plugin(storage))
        writer.open()
        self.path = path
        self.writer = writer
        self._batch = McapBatchWriter.for_writer(writer)  # None: Writer.write per message
        self._reserve = None
        self.uncommitted = 0  # sqlite3: message bytes written since the last commit

    def reserve(self):
        self._reserve = make_reserve(self.path)

    def release_reserve(self):
        """Free the reserved room (for the last chunk, the summary and metadata.yaml)."""
        release_reserve(self._reserve)
        self._reserve = None

    def add_connection(self, *args, **kwargs):
        """A bag connection (rosbags' ``Writer.add_connection``), durable at once (sqlite3)."""
        connection = self.writer.add_connection(*args, **kwargs)
        self.checkpoint()
        return connection

    def write(self, connection, batch):
        """``batch``: a list of (bag timestamp ns, serialized bytes)."""
        if self._batch is not None:
            self._batch.write(connection, batch)
        else:
            write = self.writer.write
            for stamp, data in batch:
                write(connection, stamp, data)
                self.uncommitted += len(data)

    def write_fixed(self, connection, stamps, data, size: int):
        """Messages of ``size`` bytes each, back to back in ``data``, stamped ``stamps``."""
        if self._batch is not None:
            self._batch.write_fixed(connection, stamps, data, size)
        else:
            write = self.writer.write
            for k, stamp in enumerate(stamps):
                write(connection, stamp, bytes(data[k * size:(k + 1) * size]))
            self.uncommitted += len(data)

    def checkpoint_due(self) -> bool:
        return self.uncommitted >= CHECKPOINT_BYTES

    def checkpoint(self):
        """Make what was written so far durable (sqlite3: commit; raises on a full disk)."""
        conn = getattr(getattr(self.writer, "storage", None), "conn", None)
        if conn is not None and conn.in_transaction:
            conn.commit()
        self.uncommitted = 0

    def close(self, summary: dict):
        """Write ``summary`` as the bag's custom data and close it."""
        self.writer.set_custom_data(SUMMARY_KEY, json.dumps(summary, sort_keys=True))
        self.writer.close()
