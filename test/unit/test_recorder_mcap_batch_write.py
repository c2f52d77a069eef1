"""The recorder's batched MCAP writing gives byte for byte the bag of rosbags' Writer.write
called message by message (chunks past 1 MiB, interleaved topics, equal and decreasing
stamps), and does not apply where rosbags would do more (sqlite3, per-message compression)."""

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

from ddarm_idic.bag.mcap_batch import McapBatchWriter
from ddarm_idic.bag.files import BAG_VERSION, message_definition, storage_plugin

TOPICS = {"/joint_states": "sensor_msgs/msg/JointState", "/ft_sensor/wrench": "geometry_msgs/msg/WrenchStamped",
          "/clock": "rosgraph_msgs/msg/Clock"}


def batches():
    """(topic, [(stamp, bytes), ...]) rounds as the drain thread produces them: ~3 MiB in all."""
    rng = np.random.default_rng(11)
    stamp = 1_000
    out = []
    for round_ in range(60):
        for topic in TOPICS:
            size = {"/joint_states": 140, "/ft_sensor/wrench": 76, "/clock": 12}[topic]
            batch = []
            for _ in range(int(rng.integers(0, 400))):
                stamp += int(rng.integers(-5, 40_000))  # receive times: equal and going back too
                batch.append((stamp, rng.bytes(size + int(rng.integers(0, 9)))))
            out.append((topic, batch))
    return out


def write_bag(path, batched):
    path.parent.mkdir()
    writer = Writer(path, version=BAG_VERSION, storage_plugin=storage_plugin("mcap"))
    writer.open()
    connections = {}
    for topic, msgtype in TOPICS.items():
        msgdef, rihs01 = message_definition(msgtype)
        connections[topic] = writer.add_connection(topic, msgtype, msgdef=msgdef, rihs01=rihs01)
    fast = McapBatchWriter.for_writer(writer)
    assert fast is not None
    for topic, batch in batches():
        if batched:
            fast.write(connections[topic], batch)
        else:
            for stamp, data in batch:
                writer.write(connections[topic], stamp, data)
    counts = dict(writer.counts)
    writer.close()
    return counts


def test_batched_bag_is_writer_writes_bag(tmp_path):
    total = sum(len(b) for _, b in batches())
    assert sum(len(b) * 150 for _, b in batches()) > 3 * 2**20  # several chunks
    # the same bag name in two folders: the name is written into the bag
    per_message = write_bag(tmp_path / "per_message" / "bag", batched=False)
    batched = write_bag(tmp_path / "batched" / "bag", batched=True)
    assert per_message == batched and sum(batched.values()) == total
    for name in ("bag.mcap", "metadata.yaml"):
        a = (tmp_path / "per_message" / "bag" / name).read_bytes()
        b = (tmp_path / "batched" / "bag" / name).read_bytes()
        assert a == b, name


def test_not_used_for_sqlite3_or_per_message_compression(tmp_path):
    sqlite = Writer(tmp_path / "sq", version=BAG_VERSION, storage_plugin=storage_plugin("sqlite3"))
    sqlite.open()
    assert McapBatchWriter.for_writer(sqlite) is None
    sqlite.close()
    compressed = Writer(tmp_path / "zs", version=BAG_VERSION, storage_plugin=storage_plugin("mcap"))
    compressed.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    compressed.open()
    assert McapBatchWriter.for_writer(compressed) is None
    compressed.close()
