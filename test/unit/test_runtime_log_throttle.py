"""runtime.log_throttle: one line per kind per interval, the others counted into the next line;
kinds are throttled independently; nothing is lost (lines + counts = messages)."""

import re

from ddarm_idic.runtime.log_throttle import Throttle


class Logger:
    def __init__(self):
        self.lines = []

    def warn(self, text):
        self.lines.append(text)


def test_one_line_per_interval_and_kind_with_the_count():
    now = [0.0]
    logger = Logger()
    log = Throttle(logger, 1.0, clock=lambda: now[0])
    sent = 0
    for k in range(100):  # 100 messages over 2.5 s
        now[0] = k * 0.025
        log("a", "warn", "fault a")
        sent += 1
    assert log("b", "warn", "fault b")  # another kind is not throttled by "a"
    now[0] = 10.0
    log("a", "warn", "fault a")
    sent += 1
    lines = [line for line in logger.lines if line.startswith("fault a")]
    assert len(lines) == 4  # at 0, 1.0, 2.0 and 10.0 s
    counts = [int(n) for n in re.findall(r"\((\d+) more like this", "\n".join(lines))]
    assert counts == [39, 39, 19]
    assert len(lines) + sum(counts) == sent
    assert "in the last 8.0 s" in lines[-1]
