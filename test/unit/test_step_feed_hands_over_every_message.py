"""A MessageFeed hands every message from the producing thread to the taking thread, in order,
none twice, none lost, while both run at once (the simulator's loop and the recorder's drain
thread); a message of another size is refused."""

import struct
import threading

import pytest

from ddarm_idic.bag.step_feed import MessageFeed

SIZE = 24


def message(k: int) -> bytes:
    return struct.pack("<QQQ", k, k * 3 + 1, k ^ 0x5A5A)  # SIZE bytes that name their step


def test_concurrent_producer_and_taker_lose_nothing():
    feed = MessageFeed("/joint_states", "sensor_msgs/msg/JointState", SIZE)
    extend, append = feed.appenders()
    count = 200_000
    done = threading.Event()
    buffer = bytearray(SIZE)  # one buffer patched in place, as the simulator's templates

    def produce():
        for k in range(count):
            buffer[:] = message(k)
            if k % 2:
                feed.put(k * 40_000, buffer)
            else:
                extend(buffer)
                append(k * 40_000)
        done.set()

    stamps, data = [], bytearray()
    thread = threading.Thread(target=produce)
    thread.start()
    takes = 0
    while not done.is_set() or len(feed):
        s, d = feed.take()
        assert len(d) == len(s) * SIZE
        stamps += s
        data += d
        takes += 1
    thread.join()
    assert takes > 1  # taken while the producer was running
    assert stamps == [k * 40_000 for k in range(count)]
    assert bytes(data) == b"".join(message(k) for k in range(count))
    assert feed.take() == ([], bytearray())


def test_a_message_of_another_size_is_refused():
    feed = MessageFeed("/ft_sensor/wrench", "geometry_msgs/msg/WrenchStamped", SIZE)
    with pytest.raises(ValueError, match="25 bytes in a feed of 24-byte"):
        feed.put(0, bytes(SIZE + 1))
    assert len(feed) == 0
    with pytest.raises(ValueError):
        MessageFeed("/x", "std_msgs/msg/Empty", 0)
