"""A machine-stall probe for the soak: a 1 ms sleeper pinned to one CPU.

Each second it prints ``<system ns> <largest wake-up gap beyond 1 ms, in ms> <wake-ups>``. Run at
a SCHED_FIFO priority above every node (``chrt -f 90``), it needs almost no CPU, so a gap it sees
is time its CPU gave nobody in the run: the kernel or the host (a VM's vCPU not scheduled, which
``/proc/stat``'s steal counts); a stall of a node with no gap here is the node's own.

    chrt -f 90 python -m bench.stall_probe --cpu 0
"""

from __future__ import annotations

import argparse
import os
import sys
import time


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cpu", type=int, required=True, help="the CPU to pin to")
    parser.add_argument("--period-ms", type=float, default=1.0)
    args = parser.parse_args(argv)
    os.sched_setaffinity(0, {args.cpu})
    period = args.period_ms / 1e3
    mono, sleep, out = time.monotonic_ns, time.sleep, sys.stdout
    last = mono()
    second_end = last + 1_000_000_000
    worst, wakes = 0, 0
    try:
        while True:
            sleep(period)
            now = mono()
            gap = now - last - int(period * 1e9)
            last = now
            wakes += 1
            if gap > worst:
                worst = gap
            if now >= second_end:
                out.write(f"{time.time_ns()} {max(worst, 0) / 1e6:.3f} {wakes}\n")
                out.flush()
                worst, wakes = 0, 0
                second_end = now + 1_000_000_000
    except (KeyboardInterrupt, BrokenPipeError):
        return 0


if __name__ == "__main__":
    sys.exit(main())
