"""Soak benchmark: the real-arm controller for an hour under load (bench/README.md, "Soak").

``fake_arm_driver`` (1 kHz on the wall clock) and ``idic_controller`` (``mode: realtime``), both
from ``config/real_arm.yaml``, a circle of ``~/target_pose`` targets streamed by this process at
50 Hz for the whole run (free space, the wall never reached) and ``--loaders`` CPU-bound busy loops.
Measured from outside the controller (this process's own DDS readers, /proc) per minute after a
warm-up; written to ``bench/results/<name>.json`` and ``.md``; the pass/fail rule of the issue
(``bench/soak_figures.py``). Not part of ``make test`` or ``make bench``: ``make soak``.

    python -m bench.bench_soak --minutes 60 --loaders 2
"""

from __future__ import annotations

import argparse
import array
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

from bench import soak_figures as F
from bench.bench_real_arm import _start, _stop, commands
from ddarm_idic.contract import topics as T

NS = F.NS
PERIOD_NS = 4_000_000  # config/real_arm.yaml: control_rate 250 Hz
BENCH_FIFO = 40  # with --fifo: this process's SCHED_FIFO priority (below driver and controller)
STALE_TIMEOUT_NS = 50_000_000  # max(stale_periods 10 x 1 ms, stale_timeout_min 0.05 s)
CENTRE, RADIUS, TURN_S = (0.3, 0.0), 0.1, 4.0  # the driver starts the hand at (0.2, 0)
RESUMED = "valid JointState again: control resumed"
STALE_WARN_RE = re.compile(r"\[WARN\] \[(\d+)\.(\d+)\] \[idic_controller\]: no valid JointState "
                           r"for ([\d.]+) s")
SAFE_RE = re.compile(r"\((\d+) waited for their wrench, (\d+) joins, (\d+) safe commands\)")
LATENCY_RE = re.compile(r"state stamp to command published ([\d.]+) ms median, "
                        r"([\d.]+) ms p99, ([\d.]+) ms max")
SLOW_TICK_RE = re.compile(r"tick at ([\d.]+) s took ([\d.]+) ms")
GC_PAUSE_RE = re.compile(r"\[WARN\] \[(\d+\.\d+)\] \[idic_controller\]: a garbage collection "
                         r"\(generation (\d+)\) paused the controller ([\d.]+) ms")
SUMMARY_RE = re.compile(r"summary cycles=(\d+) late_cycles=(\d+) max_late_s=([\d.]+) "
                        r"commands=(\d+) rejected_commands=(\d+) peak_contact_force_N=(\S+)"
                        r"(?: max_late_at_s=([\d.]+))?")


def target(t_s: float):
    """The streamed target at ``t_s`` s after the stream's start: one turn per TURN_S."""
    angle = math.pi + 2 * math.pi * t_s / TURN_S
    return CENTRE[0] + RADIUS * math.cos(angle), CENTRE[1] + RADIUS * math.sin(angle)


# ------------------------------------------------------------------ /proc


def proc_cpu_s(pid: int):
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def proc_rss_mb(pid: int):
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return None


# ------------------------------------------------------------------ the bench's node


class Meter:
    """The bench's node: streams the targets; its reader thread takes /idic/command,
    /idic/task_error and /joint_states serialized, outside any executor; ~/status by callback."""

    def __init__(self, env):
        import rclpy
        from geometry_msgs.msg import PoseStamped
        from rclpy.executors import SingleThreadedExecutor

        from ddarm_idic.ros import qos as Q
        from ddarm_idic.ros.rclpy_internal import SubscriptionWaitSet, TakeOnlySubscription

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = node = rclpy.create_node("bench_soak", context=self.context)
        deep = Q.profile(T.Qos("reliable", "volatile", 5000))
        self._subs = {
            "command": TakeOnlySubscription(node, Q.message_class(T.COMMAND.type),
                                            T.COMMAND.name, deep),
            "error": TakeOnlySubscription(node, Q.message_class(T.TASK_ERROR.type),
                                          T.TASK_ERROR.name, deep),
            "state": TakeOnlySubscription(node, Q.message_class(T.JOINT_STATES.type),
                                          T.JOINT_STATES.name, deep),
        }
        self._guard = node.create_guard_condition(lambda: None)
        self._wait_set = SubscriptionWaitSet(self.context, list(self._subs.values()),
                                             [self._guard])
        self.lock = threading.Lock()
        self._reset_buffers()
        self.commands_total = 0
        self.gaps = F.GapTracker(threshold_ns=10_000_000)  # driver states: steps >= 10 ms
        self.newest_state = None  # serialized
        self.status_events = []  # (system ns, state_input, source, lifecycle)
        self.stale_ns = []  # system ns of each transition to state_input "stale"
        Q.subscription(node, T.CONTROLLER_STATUS, self._on_status,
                       T.Qos("reliable", "transient_local", 100))
        self._pose = PoseStamped()
        self._pose.header.frame_id = "base_link"
        self.target_pub = Q.publisher(node, T.TARGET_POSE)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(node)
        self._running = True
        self._threads = [threading.Thread(target=self._spin, daemon=True),
                         threading.Thread(target=self._read, daemon=True)]
        for thread in self._threads:
            thread.start()

    def _reset_buffers(self):
        self.cmd_stamp, self.cmd_written, self.cmd_received = (array.array("q") for _ in range(3))
        self.err_stamp, self.err_value = array.array("q"), array.array("d")

    def _spin(self):
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:
                if self._running:
                    raise

    def _on_status(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        now = time.time_ns()
        entry = (now, values.get("state_input"), values.get("source"), values.get("lifecycle"))
        with self.lock:
            previous = self.status_events[-1][1] if self.status_events else None
            self.status_events.append(entry)
            if entry[1] == "stale" and previous != "stale":
                self.stale_ns.append(now)

    def _read(self):
        from rclpy.serialization import deserialize_message

        from ddarm_idic.runtime.state_intake import peek_stamp_ns

        cmd, err, state = self._subs["command"], self._subs["error"], self._subs["state"]
        err_type = err.msg_type
        with self._wait_set as wait_set:
            while self._running:
                wait_set.wait(100_000_000)
                while (got := cmd.take()) is not None:
                    raw, info = got
                    stamp = peek_stamp_ns(raw)
                    with self.lock:
                        self.cmd_stamp.append(stamp)
                        self.cmd_written.append(info["source_timestamp"])
                        self.cmd_received.append(info["received_timestamp"])
                        self.commands_total += 1
                while (got := err.take()) is not None:
                    msg = deserialize_message(got[0], err_type)
                    v = msg.vector
                    stamp = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
                    with self.lock:
                        self.err_stamp.append(stamp)
                        self.err_value.append(math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z))
                while (got := state.take()) is not None:
                    raw, info = got
                    self.gaps.feed(peek_stamp_ns(raw), info["publication_sequence_number"])
                    self.newest_state = raw

    def take(self):
        """The samples since the last take (arrays), the buffers emptied."""
        with self.lock:
            out = (np.frombuffer(self.cmd_stamp, dtype=np.int64).copy(),
                   np.frombuffer(self.cmd_written, dtype=np.int64).copy(),
                   np.frombuffer(self.cmd_received, dtype=np.int64).copy(),
                   np.frombuffer(self.err_stamp, dtype=np.int64).copy(),
                   np.frombuffer(self.err_value, dtype=np.float64).copy())
            self._reset_buffers()
        return out

    def newest_position(self, arm):
        """The end-effector position of the newest driver state (forward kinematics), or None."""
        from rclpy.serialization import deserialize_message
        from sensor_msgs.msg import JointState

        from ddarm_idic.core.kinematics import end_effector_position

        raw = self.newest_state
        if raw is None:
            return None
        msg = deserialize_message(raw, JointState)
        q = np.array([msg.position[list(msg.name).index(n)] for n in arm.joint_names])
        return end_effector_position(arm, q)

    def publish_target(self, x: float, y: float):
        from ddarm_idic.ros import parameters as P

        P.set_stamp(self._pose.header.stamp, time.time_ns())
        p = self._pose.pose.position
        p.x, p.y, p.z = x, y, 0.0
        self._pose.pose.orientation.w = 1.0
        self.target_pub.publish(self._pose)

    def close(self):
        self._running = False
        self._guard.trigger()
        for thread in self._threads:
            thread.join(timeout=5.0)
        self.executor.shutdown()
        for sub in self._subs.values():
            sub.destroy()
        self.node.destroy_node()
        self.context.try_shutdown()


# ------------------------------------------------------------------ the run


class Minutes:
    """Cuts the measured samples into minutes (by their state stamps) as they come."""

    def __init__(self, start_ns: int):
        self.start_ns = start_ns
        self.rows = []
        self.latency_ms = []  # per minute, arrival, for the run's percentiles
        self.written_ms = []
        self._pending = [np.empty(0, np.int64)] * 4 + [np.empty(0)]
        self._last_tick = None

    def add(self, taken):
        self._pending = [np.concatenate([a, b]) for a, b in zip(self._pending, taken)]

    def close_minute(self, extra: dict) -> dict:
        k = len(self.rows)
        cmd_stamp, written, received, err_stamp, err = self._pending
        end_ns = self.start_ns + (k + 1) * F.MINUTE_NS
        cmd_in = (F.minute_of(cmd_stamp, self.start_ns) == k)
        err_in = (F.minute_of(err_stamp, self.start_ns) == k)
        keep_cmd, keep_err = cmd_stamp >= end_ns, err_stamp >= end_ns
        ticks = cmd_stamp[cmd_in]
        latency = (received[cmd_in] - ticks) / 1e6
        latency_written = (written[cmd_in] - ticks) / 1e6
        row = F.minute_row(k, ticks, latency, err[err_in], PERIOD_NS, self._last_tick)
        row["worst_ticks"] = F.worst_ticks(err_stamp[err_in], err[err_in], ticks, latency)
        lw = F.percentiles(latency_written)
        row["latency_written_ms"] = {key: lw[key] for key in ("p50", "p99", "max")}
        row.update(extra)
        if ticks.size:
            self._last_tick = int(ticks.max())
        self.latency_ms.append(latency)
        self.written_ms.append(latency_written)
        self.rows.append(row)
        self._pending = [cmd_stamp[keep_cmd], written[keep_cmd], received[keep_cmd],
                         err_stamp[keep_err], err[keep_err]]
        return row


def progress_line(row: dict) -> str:
    lat, err = row["latency_ms"], row["tracking_error_mm"]
    fmt = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731
    return (f"minute {row['minute'] + 1}: {row['ticks']} ticks, {row['missed_periods']} missed "
            f"periods, latency p50 {fmt(lat['p50'], '.3f')} / p99 {fmt(lat['p99'], '.3f')} / max "
            f"{fmt(lat['max'], '.3f')} ms, error max {fmt(err['max'], '.4f')} mm, stale "
            f"{row['stale_events']}, target distance max {fmt(row['target_distance_mm'], '.2f')} "
            f"mm, controller RSS {fmt(row['controller_rss_mb'], '.1f')} MB, CPU controller "
            f"{fmt(row['cpu_cores']['controller'], '.2f')} driver "
            f"{fmt(row['cpu_cores']['driver'], '.2f')} loaders "
            f"{fmt(row['cpu_cores']['loaders'], '.2f')} cores, load {row['load_average']:.2f}")


def _normal_policy():
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def start_loaders(n: int):
    """``n`` busy loops at the normal policy (never this process's FIFO, with ``--fifo``)."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"], start_new_session=True,
                             preexec_fn=_normal_policy) for _ in range(n)]


def stop_loaders(loaders):
    for proc in loaders:
        proc.kill()
    for proc in loaders:
        proc.wait()


PROBE_FIFO = 90  # with --fifo: the stall probes' priority, above every node


class StallProbes:
    """One :mod:`bench.stall_probe` per CPU (at FIFO 90 with ``--fifo``): the largest gap each
    CPU gave nobody, per second; and the host's steal time (/proc/stat). A node's stall with no
    probe gap is the node's own; one with a probe gap on every CPU is the machine's."""

    def __init__(self, fifo: bool):
        prio = ["chrt", "-f", str(PROBE_FIFO)] if fifo else []
        self.samples = []  # (system ns, cpu, gap ms)
        self.lock = threading.Lock()
        self.procs = []
        for cpu in sorted(os.sched_getaffinity(0)):
            proc = subprocess.Popen(prio + [sys.executable, "-m", "bench.stall_probe", "--cpu",
                                            str(cpu)], stdout=subprocess.PIPE, text=True,
                                    start_new_session=True)
            self.procs.append(proc)
            threading.Thread(target=self._read, args=(proc, cpu), daemon=True).start()
        self._steal = steal_ms()

    def _read(self, proc, cpu):
        for line in proc.stdout:
            ns, gap, _wakes = line.split()
            with self.lock:
                self.samples.append((int(ns), cpu, float(gap)))

    def minute(self) -> dict:
        """Since the last call: the largest gap per CPU (ms) and the steal time (ms)."""
        with self.lock:
            taken, self.samples = self.samples, []
        worst = {}
        for _ns, cpu, gap in taken:
            worst[cpu] = max(worst.get(cpu, 0.0), gap)
        before, self._steal = self._steal, steal_ms()
        return {"probe_max_gap_ms": [worst.get(c) for c in range(len(self.procs))],
                "steal_ms": (self._steal - before if None not in (before, self._steal)
                             else None)}, [(ns / NS, c, g) for ns, c, g in taken if g >= 10.0]

    def stop(self):
        for proc in self.procs:
            proc.kill()
        for proc in self.procs:
            proc.wait()


def steal_ms():
    """The machine's steal time so far (ms, all CPUs; /proc/stat), None where unknown."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()
        return int(fields[8]) * 1000.0 / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


#: what the run itself has on its topics: (publishers, subscribers) by topic
OWN_GRAPH = {T.JOINT_STATES.name: (1, 2),  # the driver; the controller and this bench
             T.COMMANDS.name: (1, 1),  # the controller; the driver
             T.COMMAND.name: (1, 1),  # the controller; this bench
             T.TARGET_POSE.name: (1, 1)}  # this bench; the controller


def graph_counts(node) -> dict:
    """Publishers and subscribers per topic of the run (:data:`OWN_GRAPH`): more than the run's
    own is another run in this domain (a test's recorder that joined it, say)."""
    return {name: [node.count_publishers(name), node.count_subscribers(name)]
            for name in OWN_GRAPH}


def foreign(counts: dict) -> bool:
    """Whether ``counts`` (:func:`graph_counts`) has an endpoint the run does not own."""
    return any(p > OWN_GRAPH[name][0] or s > OWN_GRAPH[name][1]
               for name, (p, s) in counts.items())


def run(args, env) -> dict:
    from ddarm_idic.core.model import load_arm_model

    workdir = Path(args.workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    arm = load_arm_model()
    drv_cmd, ctl_cmd = commands("fake")
    policy = None
    if args.fifo:  # each node its priority (0: SCHED_OTHER, not this process's FIFO)
        drv_cmd = (["chrt", "-f", str(args.fifo[0])] if args.fifo[0] else ["chrt", "-o", "0"]
                   ) + drv_cmd
        ctl_cmd = (["chrt", "-f", str(args.fifo[1])] if args.fifo[1] else ["chrt", "-o", "0"]
                   ) + ctl_cmd
        # the instrument keeps up too (as bench_real_arm's): its DDS threads inherit the policy
        policy = os.sched_getscheduler(0), os.sched_getparam(0)
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(BENCH_FIFO))
    meter = Meter(env)
    probes = StallProbes(bool(args.fifo))
    probe_gaps = []  # (system s, cpu, ms) of each second with a gap of 10 ms or more
    loaders = start_loaders(args.loaders)
    procs = {}
    minutes = None
    aborted = None
    try:
        procs["driver"] = _start(drv_cmd, env, workdir / "driver.log")
        procs["controller"] = _start(ctl_cmd, env, workdir / "controller.log")
        deadline = time.monotonic() + 180.0
        while meter.commands_total < 100:  # commanding on the driver's states
            if time.monotonic() > deadline or any(p.poll() is not None for p in procs.values()):
                raise RuntimeError("the controller did not start commanding:\n"
                                   + (workdir / "controller.log").read_text()[-3000:])
            time.sleep(0.05)
        print(f"controller commanding; streaming targets, warm-up {args.warmup:g} s", flush=True)
        every = 1.0 / args.stream_rate
        probe_every = max(1, int(round(args.stream_rate / 10)))  # the arm's distance at 10 Hz
        stream0 = time.monotonic()
        measure0 = stream0 + args.warmup
        start_ns = rss_start = cpu_prev = None
        distances, k, n, stale_seen = [], 0, 0, 0
        while k < args.minutes:
            when = stream0 + n * every
            delay = when - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            meter.publish_target(*target(when - stream0))
            n += 1
            if any(p.poll() is not None for p in procs.values()):
                aborted = "a node exited: " + ", ".join(
                    f"{name} {p.returncode}" for name, p in procs.items() if p.poll() is not None)
                break
            if start_ns is None:
                if when < measure0:
                    continue
                start_ns = time.time_ns()
                minutes = Minutes(start_ns)
                meter.take()  # the warm-up's samples
                probes.minute()
                rss_start = proc_rss_mb(procs["controller"].pid)
                cpu_prev = cpu_sample(procs, loaders)
                meter.gaps.max_gap_ns = 0
                with meter.lock:
                    stale_seen = len(meter.stale_ns)
                print(f"measuring from here: controller RSS {rss_start:.1f} MB", flush=True)
            if n % probe_every == 0:
                x = meter.newest_position(arm)
                if x is not None:
                    distances.append(math.dist(x[:2], target(when - stream0)))
            if when < measure0 + 60.0 * (k + 1) + 0.5:  # half a second for the last samples
                continue
            minutes.add(meter.take())
            cpu_now = cpu_sample(procs, loaders)
            with meter.lock:
                stale = meter.stale_ns[stale_seen:]
                stale_seen = len(meter.stale_ns)
            extra = {
                "stale_events": len(stale),
                "target_distance_mm": max(distances) * 1e3 if distances else None,
                "driver_max_gap_ms": meter.gaps.max_gap_ns / 1e6,
                "controller_rss_mb": proc_rss_mb(procs["controller"].pid),
                "cpu_cores": {key: (cpu_now[key] - cpu_prev[key]) / 60.0 for key in cpu_now},
                "load_average": os.getloadavg()[0],
                "graph": graph_counts(meter.node),
            }
            machine, big = probes.minute()
            extra.update(machine)
            probe_gaps += big
            meter.gaps.max_gap_ns = 0
            cpu_prev, distances = cpu_now, []
            print(progress_line(minutes.close_minute(extra)), flush=True)
            k += 1
        rss_end = proc_rss_mb(procs["controller"].pid) if procs["controller"].poll() is None \
            else None
        with meter.lock:
            stale_all = list(meter.stale_ns[:])
            status_events = list(meter.status_events)
        silences = meter.gaps.silences(STALE_TIMEOUT_NS)
        all_gaps = list(meter.gaps.gaps)
        driver_states = meter.gaps.count
    finally:
        codes = {name: _stop(p) for name, p in reversed(list(procs.items()))}
        stop_loaders(loaders)
        probes.stop()
        meter.close()
        if policy is not None:
            os.sched_setscheduler(0, policy[0], policy[1])
    logs = {name: (workdir / f"{name}.log").read_text(errors="replace") for name in procs}
    summary = summarize(args, minutes, rss_start, rss_end, stale_all, silences, all_gaps,
                        driver_states, status_events, logs, codes, aborted)
    summary["summary"]["probe_gaps_ge_10ms"] = probe_gaps
    return summary


def cpu_sample(procs, loaders) -> dict:
    cpu = lambda pid: proc_cpu_s(pid) or 0.0  # noqa: E731
    return {"controller": cpu(procs["controller"].pid), "driver": cpu(procs["driver"].pid),
            "loaders": sum(cpu(p.pid) for p in loaders)}


def summarize(args, minutes, rss_start, rss_end, stale_ns, silences, all_gaps, driver_states,
              status_events, logs, codes, aborted) -> dict:
    lost_gaps = [g for g in all_gaps if g[2] != 1]
    rows = minutes.rows if minutes else []
    latency = np.concatenate(minutes.latency_ms) if rows else np.empty(0)
    written = np.concatenate(minutes.written_ms) if rows else np.empty(0)
    lat, lw = F.percentiles(latency), F.percentiles(written)
    measured_stale = [t for t in stale_ns if minutes and t >= minutes.start_ns]
    resumed = logs.get("controller", "").count(RESUMED)
    warnings = [(int(sec) * NS + int(frac.ljust(9, "0")[:9]), int(float(d) * NS))
                for sec, frac, d in STALE_WARN_RE.findall(logs.get("controller", ""))]
    windows = F.stale_windows(measured_stale, warnings, STALE_TIMEOUT_NS)
    false_stale, explained = F.classify_stale(windows, silences, STALE_TIMEOUT_NS)
    windows_all = F.stale_windows(stale_ns, warnings, STALE_TIMEOUT_NS)
    false_whole_run = F.classify_stale(windows_all, silences, STALE_TIMEOUT_NS)[0]
    # a stale period the status missed but the log has (resumed lines) counts as false
    false_stale += max(0, resumed - len(stale_ns))
    ctl = logs.get("controller", "")
    safe = SAFE_RE.search(ctl)
    own = LATENCY_RE.search(ctl)
    drv = SUMMARY_RE.search(logs.get("driver", ""))
    sources = sorted({e[2] for e in status_events if e[2]})
    summary = {
        "minutes": len(rows),
        "ticks": int(sum(r["ticks"] for r in rows)),
        "missed_periods": int(sum(r["missed_periods"] for r in rows)),
        "late_ticks": int(sum(r["late_ticks"] for r in rows)),
        "latency_p50_ms": lat["p50"], "latency_p99_ms": lat["p99"], "latency_max_ms": lat["max"],
        "latency_written_ms": {k: lw[k] for k in ("p50", "p99", "max")},
        "stale_events": len(measured_stale) + max(0, resumed - len(stale_ns)),
        "stale_events_whole_run": len(stale_ns), "control_resumed_log_lines": resumed,
        "false_stale_stops_whole_run": false_whole_run,  # the warm-up too
        "false_stale_stops": false_stale, "stale_explained_by_driver_silence": explained,
        "driver_silences_ge_stale_timeout": len(silences),
        "driver_state_gaps_with_losses": len(lost_gaps),
        # every stale event: the controller's silence (s, system clock) and what explains it
        "stale_detail": [{"from_s": lo / NS, "to_s": hi / NS, "false": F.classify_stale(
            [(lo, hi)], silences, STALE_TIMEOUT_NS)[0] == 1} for lo, hi in windows_all],
        "driver_gaps_ge_stale_timeout": [  # (start s, length ms, sequence step)
            (a / NS, (b - a) / 1e6, seq) for a, b, seq in all_gaps if b - a >= STALE_TIMEOUT_NS],
        "driver_states_received": driver_states,
        "rss_start_mb": rss_start, "rss_end_mb": rss_end,
        "rss_growth_mb": (rss_end - rss_start) if rss_start and rss_end else None,
        "tracking_error_max_mm": [r["tracking_error_mm"]["max"] for r in rows],
        "sources_seen": sources,
        # the controller's own "tick at ... took" lines: (tick stamp s, ms)
        "controller_slow_ticks": [(float(t), float(ms)) for t, ms in SLOW_TICK_RE.findall(ctl)],
        # its watchdog's warnings of a collection over 50 ms: (log time s, generation, ms)
        "controller_gc_pauses": [(float(t), int(g), float(ms))
                                 for t, g, ms in GC_PAUSE_RE.findall(ctl)],
        "minutes_with_foreign_endpoints": [r["minute"] + 1 for r in rows
                                           if foreign(r.get("graph", {}))],
        "controller_exit": {
            "safe_commands": int(safe.group(3)) if safe else None,
            "joins": int(safe.group(2)) if safe else None,
            "latency_ms_last_100000_ticks": ({"p50": float(own.group(1)),
                                              "p99": float(own.group(2)),
                                              "max": float(own.group(3))} if own else None),
        },
        "driver_exit": ({"cycles": int(drv.group(1)), "late_cycles": int(drv.group(2)),
                         "max_late_s": float(drv.group(3)),
                         # s after the driver's loop started (the measured minutes start later)
                         "max_late_at_s": float(drv.group(7)) if drv.group(7) else None,
                         "commands": int(drv.group(4)),
                         "peak_contact_force_N": float(drv.group(6))} if drv else None),
        "exit_codes": codes,
        "tracebacks": "Traceback" in ctl + logs.get("driver", ""),
        "aborted": aborted,
    }
    summary["verdict"] = F.verdict(summary)
    if aborted or len(rows) < args.minutes:
        summary["verdict"]["pass"] = False
    return {"options": {"minutes": args.minutes, "loaders": args.loaders,
                        "warmup_s": args.warmup, "stream_rate_hz": args.stream_rate,
                        "fifo": args.fifo, "circle": {"centre": CENTRE, "radius": RADIUS,
                                                      "turn_s": TURN_S}},
            "summary": summary, "minutes": rows}


def markdown(payload: dict) -> str:
    s, m = payload["summary"], payload["machine"]
    def fmt(v, f=".3f"):
        return "–" if v is None else str(v) if isinstance(v, int) else format(v, f)

    lines = [
        f"# Soak: {s['minutes']} min, {payload['options']['loaders']} loaders "
        f"({m['date']}, {m['cores']} cores, load at start "
        f"{fmt(m['load_average_at_start'][0], '.2f')})",
        "",
        "| check | measured | limit | pass |", "|---|---|---|---|",
    ]
    for name, c in s["verdict"]["checks"].items():
        ok = "yes" if c["pass"] else "NO"
        lines.append(f"| {name} | {fmt(c['value'])} | {c['limit']} | {ok} |")
    lines += [
        "", f"Overall: **{'PASS' if s['verdict']['pass'] else 'FAIL'}**; ticks {s['ticks']}, "
        f"missed periods {s['missed_periods']}, ticks later than a period {s['late_ticks']}, "
        f"latency (state stamp to /idic/command received) p50 {fmt(s['latency_p50_ms'])} / p99 "
        f"{fmt(s['latency_p99_ms'])} / max {fmt(s['latency_max_ms'])} ms, stale events "
        f"{s['stale_events']} ({s['false_stale_stops']} false), RSS {fmt(s['rss_start_mb'], '.1f')}"
        f" -> {fmt(s['rss_end_mb'], '.1f')} MB.",
        "",
        "| minute | ticks | missed periods | latency p50 / p99 / max (ms) | tracking error max / "
        "p99 (mm) | stale | target distance max (mm) | RSS (MB) | CPU controller / driver / "
        "loaders (cores) | load | idle-CPU gap max per CPU (ms) | steal (ms) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in payload["minutes"]:
        lat, err, cpu = r["latency_ms"], r["tracking_error_mm"], r["cpu_cores"]
        lines.append(
            f"| {r['minute'] + 1} | {r['ticks']} | {r['missed_periods']} | {fmt(lat['p50'])} / "
            f"{fmt(lat['p99'])} / {fmt(lat['max'])} | {fmt(err['max'], '.4f')} / "
            f"{fmt(err['p99'], '.4f')} | {r['stale_events']} | "
            f"{fmt(r['target_distance_mm'], '.2f')} | {fmt(r['controller_rss_mb'], '.1f')} | "
            f"{cpu['controller']:.2f} / {cpu['driver']:.2f} / {cpu['loaders']:.2f} | "
            f"{r['load_average']:.2f} | "
            f"{' / '.join(fmt(g, '.1f') for g in r.get('probe_max_gap_ms', [])) or '–'} | "
            f"{fmt(r.get('steal_ms'), '.0f')} |")
    slow = s.get("controller_slow_ticks", [])
    pauses = s.get("controller_gc_pauses", [])
    gaps = s.get("probe_gaps_ge_10ms", [])
    others = s.get("minutes_with_foreign_endpoints", [])
    lines += [
        "", "The idle-CPU gap: the largest wake-up delay of a 1 ms sleeper pinned to each CPU at "
        "FIFO 90 (bench/stall_probe.py; at the normal policy without `--fifo`): time that CPU "
        "gave none of the run's processes.",
        "", f"Controller's slow ticks (its own `tick ... took` lines): {len(slow)}"
        + "".join(f"; {ms:.1f} ms at {time.strftime('%H:%M:%S', time.gmtime(t))}"
                  for t, ms in slow[:10]),
        f"Controller's garbage collections over 50 ms: {len(pauses)}"
        + "".join(f"; {ms:.1f} ms (generation {g}) at {time.strftime('%H:%M:%S', time.gmtime(t))}"
                  for t, g, ms in pauses[:10]),
        f"Seconds with an idle-CPU gap of 10 ms or more: {len(gaps)}"
        + "".join(f"; CPU {c} {g:.1f} ms at {time.strftime('%H:%M:%S', time.gmtime(t))}"
                  for t, c, g in gaps[:10]),
        f"Minutes with another run's publishers or subscribers in this domain: "
        f"{others or 'none'}.",
    ]
    return "\n".join(lines) + "\n"


def main(argv=None):
    from bench.common import RESULTS, machine, write_result
    from bench.procs import bench_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=int, default=60)
    parser.add_argument("--loaders", type=int, default=2, help="CPU-bound busy loops beside it")
    parser.add_argument("--warmup", type=float, default=20.0,
                        help="s of streaming before the first minute (and the RSS at start)")
    parser.add_argument("--stream-rate", type=float, default=50.0, help="targets per second")
    parser.add_argument("--fifo", type=int, nargs=2, default=None, metavar=("DRIVER", "CONTROLLER"),
                        help="SCHED_FIFO priorities (chrt -f) of driver and controller; 0: "
                        f"normal; the bench itself then runs at FIFO {BENCH_FIFO}")
    parser.add_argument("--workdir", type=Path, default=Path("/tmp/ddarm_idic_bench_soak"))
    parser.add_argument("--name", default="soak", help="result file name (bench/results/NAME.json)")
    args = parser.parse_args(argv)
    if args.minutes < 1 or args.loaders < 0:
        parser.error("--minutes must be >= 1 and --loaders >= 0")
    env = bench_env(domain_offset=19)
    # SIGTERM ends the run like Ctrl-C: the nodes and the loaders are stopped (finally)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    print(f"soak: {args.minutes} min, {args.loaders} loaders, ROS_DOMAIN_ID "
          f"{env['ROS_DOMAIN_ID']}, logs in {args.workdir}", flush=True)
    at_start = machine()
    payload = run(args, env)
    payload["machine"] = {**at_start, "load_average_at_end": os.getloadavg()}
    path = write_result(args.name, payload)
    payload = json.loads(path.read_text())  # with the machine
    (RESULTS / f"{args.name}.md").write_text(markdown(payload))
    s = payload["summary"]
    for name, c in s["verdict"]["checks"].items():
        print(f"{name}: {c['value']} (limit {c['limit']}): {'pass' if c['pass'] else 'FAIL'}")
    print(f"{'PASS' if s['verdict']['pass'] else 'FAIL'} -> {path}, {RESULTS / args.name}.md")
    return 0 if s["verdict"]["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
