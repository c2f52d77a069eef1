"""Run node processes for the benchmarks and sample their CPU time and peak memory from /proc."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from ddarm_idic.ros.domain_locks import DOMAIN_IDS, DOMAIN_LOCK_DIR, acquire_domain_id, try_lock
from ddarm_idic.cli.bringup import parse_summary as parse_summary_line
from ddarm_idic.ros.discovery_profile import PROFILE_VARIABLE, discovery_profile

BIN = Path(sys.executable).parent
CLK_TCK = os.sysconf("SC_CLK_TCK")


_HELD_DOMAINS: dict = {}  # domain id -> its lock file, held by this process until it exits


def _hold(domain: int) -> bool:
    """Whether this process holds ``domain``'s lock (now or from an earlier call)."""
    if domain not in _HELD_DOMAINS:
        handle = try_lock(domain)
        if handle is None:
            return False
        _HELD_DOMAINS[domain] = handle
    return True


def bench_env(domain_offset: int = 0) -> dict:
    """Environment with a ROS_DOMAIN_ID of its own (benchmarks never see test runs).

    The id is locked for this process's lifetime as the tests lock theirs
    (ddarm_idic/ros/domain_locks.py), so a test suite beside a benchmark never joins its domain.
    ``BENCH_ROS_DOMAIN_ID`` fixes it (on a machine shared with other ROS 2 runs); a fixed id
    another run holds is an error."""
    env = dict(os.environ)
    fixed = os.environ.get("BENCH_ROS_DOMAIN_ID")
    if fixed:
        domain = int(fixed)
        if not _hold(domain):
            raise RuntimeError(f"BENCH_ROS_DOMAIN_ID={fixed}: another run holds that domain "
                               f"(its lock in {DOMAIN_LOCK_DIR}); choose another or leave it unset")
    else:
        ids = list(reversed(DOMAIN_IDS))  # from the top: the tests start at their pid's offset
        domain = ids[domain_offset % len(ids)]
        if not _hold(domain):
            domain, handle = acquire_domain_id(ids)
            _HELD_DOMAINS[domain] = handle
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    # bringup's discovery profile for the benchmark's own participants too (the first-tick
    # watcher): a watcher on Fast DDS's defaults could see a busy node seconds late
    profile = discovery_profile(env)
    if profile:
        env[PROFILE_VARIABLE] = profile
    env["PYTHONUNBUFFERED"] = "1"
    env["RCUTILS_COLORIZED_OUTPUT"] = "0"
    return env


def descendants(pid: int) -> list[int]:
    """All descendant pids of ``pid`` (from /proc/*/stat parent links)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def process_name(pid: int) -> str:
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return "?"
    for part in cmd[:3]:
        name = Path(part.decode(errors="replace")).name
        if name and not name.startswith("python"):
            return name
    return "?"


def cpu_and_peak_memory(pid: int):
    """(user+system CPU seconds, VmHWM in MB) of a live process, or None."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        cpu = (int(fields[11]) + int(fields[12])) / CLK_TCK
        hwm = 0.0
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                hwm = int(line.split()[1]) / 1024.0
        return cpu, hwm
    except (OSError, IndexError, ValueError):
        return None


class ProcessSampler(threading.Thread):
    """Samples CPU and peak memory of a process tree until it exits (last values are kept).

    Every sample is kept as (time.monotonic(), CPU s) per process, so that the CPU spent in a
    window of the run (e.g. from the first control tick to the end, without the start-up) can
    be read afterwards with :meth:`cpu_in_window`."""

    def __init__(self, root_pid: int, period: float = 0.2):
        super().__init__(daemon=True)
        self.root_pid = root_pid
        self.period = period
        self.stats: dict[int, dict] = {}
        self._halt = threading.Event()

    def run(self):
        while not self._halt.is_set():
            for pid in [self.root_pid, *descendants(self.root_pid)]:
                sample = cpu_and_peak_memory(pid)
                if sample is None:
                    continue
                entry = self.stats.setdefault(
                    pid, {"name": process_name(pid), "cpu_s": 0.0, "peak_memory_mb": 0.0,
                          "samples": []}
                )
                entry["samples"].append((time.monotonic(), sample[0]))
                # a zombie has no VmHWM any more and its CPU time stops: keep the largest values
                entry["cpu_s"] = max(entry["cpu_s"], sample[0])
                entry["peak_memory_mb"] = max(entry["peak_memory_mb"], sample[1])
            self._halt.wait(self.period)

    def stop(self):
        self._halt.set()
        self.join()

    def cpu_in_window(self, start: float, end: float) -> dict:
        """CPU seconds per process name spent between two time.monotonic() instants (linear
        interpolation between samples; a process that had exited counts until its last sample)."""
        out: dict[str, float] = {}
        for entry in self.stats.values():
            samples = entry["samples"]
            used = _cpu_at(samples, end) - _cpu_at(samples, start)
            out[entry["name"]] = out.get(entry["name"], 0.0) + max(used, 0.0)
        return out

    def per_process(self) -> dict:
        out = {}
        for entry in self.stats.values():
            name = entry["name"]
            if name in out:  # a re-started node: add up CPU, keep the larger peak
                out[name]["cpu_s"] += entry["cpu_s"]
                out[name]["peak_memory_mb"] = max(out[name]["peak_memory_mb"],
                                                  entry["peak_memory_mb"])
            else:
                out[name] = {"cpu_s": entry["cpu_s"], "peak_memory_mb": entry["peak_memory_mb"]}
        return out


def _cpu_at(samples, when: float) -> float:
    """CPU seconds of one process at ``when`` from its (time, CPU) samples (0 before the first)."""
    if not samples or when < samples[0][0]:
        return 0.0
    previous = samples[0]
    for sample in samples:
        if sample[0] >= when:
            t0, c0 = previous
            t1, c1 = sample
            return c0 if t1 <= t0 else c0 + (c1 - c0) * (when - t0) / (t1 - t0)
        previous = sample
    return max(c for _, c in samples)


def parse_summary(text: str) -> dict:
    """The simulator's last ``summary key=value ...`` log line in ``text`` as a dict."""
    for line in reversed(text.splitlines()):
        values = parse_summary_line(line)
        if values:
            return values
    return {}


def run_logged(cmd, env, log_path: Path, timeout: float):
    """Run ``cmd`` with output to ``log_path``; returns (returncode, wall seconds, sampler)."""
    with open(log_path, "w") as log:
        start = time.monotonic()
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
        sampler = ProcessSampler(proc.pid)
        sampler.start()
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            code = proc.wait()
        wall = time.monotonic() - start
        sampler.stop()
    return code, wall, sampler
