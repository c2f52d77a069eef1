"""What the simulator counts while it runs, and its ``summary`` line (docs/nodes.md#simulator).

ROS-free: plain counters; :meth:`RunCounters.summary` turns them into the key=value fields.
"""

from __future__ import annotations


class RunCounters:
    """Commands, timeouts and contact of one run, with its wall-clock start."""

    def __init__(self):
        self.commands_received = 0
        self.commands_rejected = 0
        self.commands_discarded = 0  # arrived before a tick state (late duplicates)
        self.lockstep_timeouts = 0
        self.peak_force = 0.0
        self.first_contact_ns = None
        self.wall_start = None  # time.monotonic() when the loop started
        self.wall_first_command = None  # ... when the first valid command arrived

    def summary(self, steps: int, dt_ns: int, lockstep: bool, now: float) -> dict:
        """The run's figures at ``now`` (time.monotonic()); a lockstep run counts its running
        wall time from the first command (the controller's start-up is not the simulator's)."""
        wall = now - self.wall_start
        first = self.wall_first_command
        running = max(now - (first if lockstep and first else self.wall_start), 1e-9)
        sim_time = steps * dt_ns * 1e-9
        return {
            "steps": steps,
            "sim_time_s": sim_time,
            "wall_time_s": wall,
            "running_wall_time_s": running,
            "steps_per_s": steps / running,
            "real_time_factor": sim_time / running,
            "peak_contact_force_N": self.peak_force,
            "first_contact_time_s": (self.first_contact_ns * 1e-9
                                     if self.first_contact_ns is not None else float("inf")),
            "commands": self.commands_received,
            "rejected_commands": self.commands_rejected,
            "discarded_commands": self.commands_discarded,
            "lockstep_timeouts": self.lockstep_timeouts,
        }


def summary_line(summary: dict) -> str:
    """``summary k=v ...`` (floats with 6 significant digits)."""
    return "summary " + " ".join(
        f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in summary.items())
