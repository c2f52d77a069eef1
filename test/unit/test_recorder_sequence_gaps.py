"""Drop counting from publication sequence numbers (ROS-free): gaps, late joiners, two publishers."""

import random

from ddarm_idic.bag.files import SequenceTracker


def feed(numbers):
    tracker = SequenceTracker()
    for n in numbers:
        tracker.add(n)
    return tracker


def test_contiguous_numbers_lose_nothing():
    tracker = feed(range(1, 10001))
    assert (tracker.lost, tracker.missed_at_start, len(tracker.streams)) == (0, 0, 1)


def test_each_gap_counts_the_numbers_skipped():
    numbers = [n for n in range(1, 1001) if n not in (10, 11, 12, 500, 999)]
    assert feed(numbers).lost == 5


def test_a_publisher_matched_late_is_not_a_loss():
    tracker = feed(range(41, 100))
    assert tracker.lost == 0
    assert tracker.missed_at_start == 40


def test_two_interleaved_publishers_with_losses_are_counted_exactly():
    rng = random.Random(4)
    a = [n for n in range(1, 3001) if rng.random() > 0.01]  # about 30 lost, first kept
    b = [n for n in range(1, 2001) if n not in (7, 8, 1500)]
    assert a[0] == 1
    merged, ia, ib = [], 0, 0
    while ia < len(a) or ib < len(b):  # interleave in random runs, as two publishers would
        if ib >= len(b) or (ia < len(a) and rng.random() < 0.6):
            merged.append(a[ia])
            ia += 1
        else:
            merged.append(b[ib])
            ib += 1
    tracker = feed(merged)
    assert len(tracker.streams) == 2
    assert tracker.missed_at_start == 0
    assert tracker.lost == (3000 - len(a)) + 3


def test_restarted_publisher_starts_a_new_stream():
    tracker = feed(list(range(1, 101)) + list(range(1, 51)))
    assert tracker.lost == 0 and len(tracker.streams) == 2


def test_messages_without_a_number_are_counted_apart():
    tracker = feed([1, None, 2, 0, 3])
    assert tracker.unnumbered == 2 and tracker.lost == 0
