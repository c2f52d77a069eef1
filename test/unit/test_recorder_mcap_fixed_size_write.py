"""Fixed-size messages taken from in-process feeds (bag/step_feed.py) and written as one block
per batch give byte for byte the bag of rosbags' Writer.write called message by message, also
interleaved with the pair batches of subscribed topics and across chunk boundaries; a batch whose
bytes are not its count of messages is refused."""

import numpy as np
import pytest
from rosbags.rosbag2 import Writer

from ddarm_idic.bag.files import BAG_VERSION, message_definition, storage_plugin
from ddarm_idic.bag.mcap_batch import McapBatchWriter
from ddarm_idic.bag.step_feed import MessageFeed

TOPICS = {"/joint_states": "sensor_msgs/msg/JointState",
          "/ft_sensor/wrench": "geometry_msgs/msg/WrenchStamped",
          "/clock": "rosgraph_msgs/msg/Clock"}
SIZES = {"/joint_states": 140, "/ft_sensor/wrench": 76}  # the simulator's 3-joint messages


def rounds():
    """Drain rounds: the fed topics' (stamps, bytes) taken from MessageFeeds, /clock as pairs."""
    rng = np.random.default_rng(5)
    feeds = {t: MessageFeed(t, TOPICS[t], size) for t, size in SIZES.items()}
    step, clock = 0, 0
    out = []
    for _ in range(40):
        for _ in range(int(rng.integers(0, 1200))):  # steps of a round, 0 too
            step += 1
            for feed in feeds.values():
                feed.put(step * 40_000, rng.bytes(feed.size))
        for topic, feed in feeds.items():
            out.append((topic, "fixed", feed.take()))
        pairs = []
        for _ in range(int(rng.integers(0, 12))):
            clock += int(rng.integers(-3, 4_000_000))  # receive times: equal and going back too
            pairs.append((clock, rng.bytes(12)))
        out.append(("/clock", "pairs", pairs))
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
    for topic, kind, batch in rounds():
        conn = connections[topic]
        if kind == "fixed":
            stamps, data = batch
            size = SIZES[topic]
            if batched:
                fast.write_fixed(conn, stamps, data, size)
            else:
                for k, stamp in enumerate(stamps):
                    writer.write(conn, stamp, bytes(data[k * size:(k + 1) * size]))
        elif batched:
            fast.write(conn, batch)
        else:
            for stamp, data in batch:
                writer.write(conn, stamp, data)
    counts = dict(writer.counts)
    writer.close()
    return counts


def test_fixed_size_batches_give_the_per_message_bag(tmp_path):
    data_bytes = sum(len(b[1]) for _, kind, b in rounds() if kind == "fixed")
    assert data_bytes > 4 * 2**20  # several chunks
    per_message = write_bag(tmp_path / "per_message" / "bag", batched=False)
    batched = write_bag(tmp_path / "batched" / "bag", batched=True)
    assert per_message == batched
    for name in ("bag.mcap", "metadata.yaml"):
        a = (tmp_path / "per_message" / "bag" / name).read_bytes()
        b = (tmp_path / "batched" / "bag" / name).read_bytes()
        assert a == b, name


def test_a_batch_must_be_whole_messages(tmp_path):
    writer = Writer(tmp_path / "bag", version=BAG_VERSION, storage_plugin=storage_plugin("mcap"))
    writer.open()
    msgdef, rihs01 = message_definition(TOPICS["/joint_states"])
    conn = writer.add_connection("/joint_states", TOPICS["/joint_states"], msgdef=msgdef,
                                 rihs01=rihs01)
    with pytest.raises(ValueError, match="not 2 messages of 140 bytes"):
        McapBatchWriter.for_writer(writer).write_fixed(conn, [1, 2], bytes(279), 140)
    writer.close()
