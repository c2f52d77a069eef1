"""Benchmark 5: the controller as on a real arm, in real time, on the wall clock.

The documented real-arm setup (``config/real_arm.yaml``: controller ``mode: realtime``,
``use_sim_time: false``) against a driver that does not wait for it:

* ``--driver fake``: ``fake_arm_driver``, a ros2_control-like hardware loop at 1 kHz
  (physics advanced to the wall time each cycle, states stamped with the system time
  they describe, the newest command applied), with the F/T sensor convention of a
  real sensor, a gripper joint in the joint states and the model from robot_description;
* ``--driver simulator``: the package's ``simulator`` in ``mode: realtime`` with
  ``stamp_clock: system`` (its states stamped with the system clock, no /clock).

This process publishes the paper's circle on ``/idic/reference`` stamped on the system
clock: ``--lead S`` s in the future (announced ahead), or ``--late S`` s in the past (a
reference that arrives after its start: joined from the arm).  It records the
controller's ``/idic/task_error`` (measured state at its stamp), ``/idic/contact_force``,
``/idic/command`` and (fake driver, 1 kHz) ``/joint_states``, and reports:

* max tracking error before the first contact, from the controller's task error and
  (fake driver) independently from the driver's states (forward kinematics against the
  closed-form path at the state's stamp); for a late reference, after the join;
* mean contact force over the contact phase (ticks with f != 0);
* peak end-effector speed before contact (fake driver: |J q'| of the driver's states) and
  the largest step between consecutive commands before contact;
* the controller's measured latency (state stamp to command published) from its exit line.

Results: ``bench/results/real_arm_<driver>[_late].json``.  Tests import :func:`run_once`.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np

from ddarm_idic.contract import topics as T

REPO = Path(__file__).resolve().parents[1]
REAL_ARM = REPO / "config" / "real_arm.yaml"
DEMO = REPO / "config" / "ddarm_idic.yaml"


def script(name: str) -> str:
    """A console script of the package: next to the running program, in the colcon install
    (ament index) or next to the interpreter, as bringup finds the nodes."""
    from ddarm_idic.cli.bringup import find_executable_dir

    return str(find_executable_dir((name,)) / name)


NS = 1_000_000_000
WALL_X = 0.65  # m, the wall of both drivers (config files)
LATENCY_RE = re.compile(r"state stamp to command published ([\d.]+) ms median, "
                        r"([\d.]+) ms p99, ([\d.]+) ms max")
TICK_RE = re.compile(r"(\d+) ticks from (\d+) JointState messages")
RTF_RE = re.compile(r"real-time factor ([\d.]+)")


def commands(driver: str):
    """(driver command, controller command) lines."""
    if driver == "fake":
        drv = [script("fake_arm_driver"), "--ros-args", "--params-file", str(REAL_ARM)]
        ctl = [script("idic_controller"), "--ros-args", "--params-file", str(REAL_ARM),
               "-r", f"{T.WRENCH.name}:={T.BROADCASTER_WRENCH.name}"]
    elif driver == "simulator":
        drv = [script("simulator"), "--ros-args", "--params-file", str(DEMO),
               "-p", "mode:=realtime", "-p", "stamp_clock:=system"]
        ctl = [script("idic_controller"), "--ros-args", "--params-file", str(REAL_ARM),
               "-p", "model_source:=urdf_path", "-p", "ft_sign:=on_environment"]
    else:
        raise ValueError(driver)
    return drv, ctl


class Recorder:
    """The bench's own node: publishes the reference, records what the figures need."""

    def __init__(self, env, joint_states: bool, fifo=None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from ddarm_idic.contract import topics as T
        from ddarm_idic.ros import qos as Q

        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE",
                                                              "LOCALHOST")
        self._policy = None
        if fifo:  # the instrument keeps up too: its DDS threads inherit the policy from here
            self._policy = os.sched_getscheduler(0), os.sched_getparam(0)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo))
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = node = rclpy.create_node("bench_real_arm", context=self.context)
        qos = T.Qos("reliable", "volatile", 2000)  # the instrument's readers: volatile, deep
        self.errors, self.forces, self.commands, self.states, self.raw_commands = [], [], [], [], []
        stamp = lambda h: h.stamp.sec * NS + h.stamp.nanosec  # noqa: E731
        Q.subscription(node, T.TASK_ERROR, lambda m: self.errors.append(
            (stamp(m.header), math.sqrt(m.vector.x ** 2 + m.vector.y ** 2 + m.vector.z ** 2))), qos)
        Q.subscription(node, T.CONTACT_FORCE, lambda m: self.forces.append(
            (stamp(m.header), math.hypot(m.wrench.force.x, m.wrench.force.y))), qos)
        Q.subscription(node, T.COMMAND, lambda m: self.commands.append(
            (stamp(m.header), list(m.effort))), qos)
        Q.subscription(node, T.COMMANDS, lambda m: self.raw_commands.append(time.monotonic()), qos)
        if joint_states:
            Q.subscription(node, T.JOINT_STATES, lambda m: self.states.append(
                (stamp(m.header), list(m.name), list(m.position), list(m.velocity))), qos)
        self.reference_pub = Q.publisher(node, T.REFERENCE)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:
                if self._running:
                    raise

    def publish_reference(self, offset_s: float) -> int:
        """Publish the circle starting ``offset_s`` from now (system clock); its start time (ns)."""
        from ddarm_idic.core.trajectory import CirclePath
        from ddarm_idic.ros import parameters as P
        from ddarm_idic.nodes.trajectory import trajectory_message

        # built first: it takes a while
        msg = trajectory_message(CirclePath(), 250.0, 0, "base_link")
        start_ns = time.time_ns() + int(round(offset_s * NS))
        P.set_stamp(msg.header.stamp, start_ns)
        self.reference_pub.publish(msg)
        return start_ns

    def close(self):
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
        if self._policy is not None:
            os.sched_setscheduler(0, self._policy[0], self._policy[1])


def _start(cmd, env, log_path):
    log = open(log_path, "w")
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(proc, timeout=10.0):
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        except ProcessLookupError:
            pass
    return proc.returncode


def run_once(env, workdir: Path, driver="fake", lead=3.0, late=None, after_contact=None,
             controller_args=(), driver_args=(), fifo=None):
    """One run; returns the figures (see the module docstring).  ``after_contact``: stop this
    many seconds of path time after the first contact (None: run the whole path).  ``fifo``:
    run driver and controller with SCHED_FIFO priorities (driver, controller), as a real-time
    deployment does (ros2_control's controller_manager runs its loop at FIFO 50)."""
    from ddarm_idic.core.trajectory import CirclePath

    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    drv_cmd, ctl_cmd = commands(driver)
    if fifo and fifo[0]:
        drv_cmd = ["chrt", "-f", str(fifo[0])] + drv_cmd
    if fifo and fifo[1]:
        ctl_cmd = ["chrt", "-f", str(fifo[1])] + ctl_cmd
    rec = Recorder(env, joint_states=(driver == "fake"), fifo=40 if fifo else None)
    procs = []
    try:
        procs.append(_start(drv_cmd + list(driver_args), env, workdir / "driver.log"))
        procs.append(_start(ctl_cmd + list(controller_args), env, workdir / "controller.log"))
        deadline = time.monotonic() + 120.0
        while len(rec.raw_commands) < 100:  # ticking on the driver's states
            if time.monotonic() > deadline or any(p.poll() is not None for p in procs):
                raise RuntimeError("the controller did not start commanding:\n"
                                   + (workdir / "controller.log").read_text()[-3000:])
            time.sleep(0.05)
        path = CirclePath()
        start_ns = rec.publish_reference(lead if late is None else -late)
        # until the states (their stamps: a driver that lags the wall clock is waited for) reach
        # the path's end, or after_contact s past the first contact; a generous wall bound
        wall_deadline = time.monotonic() + 4 * path.duration + 30.0
        while time.monotonic() < wall_deadline:
            if any(p.poll() is not None for p in procs):
                raise RuntimeError("a node exited:\n"
                                   + (workdir / "controller.log").read_text()[-3000:])
            newest = rec.errors[-1][0] if rec.errors else 0
            touching = next((t for t, f in list(rec.forces) if f > 0.0 and t >= start_ns), None)
            if after_contact is not None and touching is not None:
                if newest >= touching + int(after_contact * NS):
                    break
            elif newest >= start_ns + int((path.duration + 0.3) * NS):
                break
            time.sleep(0.05)
        time.sleep(0.2)
    finally:
        codes = [_stop(p) for p in reversed(procs)]
        rec.close()
    logs = {name: (workdir / f"{name}.log").read_text(errors="replace")
            for name in ("driver", "controller")}
    import pickle

    with open(workdir / "recorded.pickle", "wb") as raw:  # for a closer look
        pickle.dump({"start_ns": start_ns, "errors": rec.errors, "forces": rec.forces,
                     "commands": rec.commands, "states": rec.states}, raw)
    figures = figures_from(rec, start_ns, path, late is not None, logs["controller"])
    figures.update(driver=driver, lead_s=lead if late is None else None, late_s=late, fifo=fifo,
                   exit_codes=codes, tracebacks="Traceback" in logs["controller"] + logs["driver"])
    rtf = RTF_RE.findall(logs["driver"])
    figures["driver_real_time_factor"] = [float(v) for v in rtf]
    summary = [line for line in logs["driver"].splitlines() if "summary" in line]
    figures["driver_summary"] = summary[-1] if summary else None
    return figures


def figures_from(rec, start_ns, path, late: bool, controller_log: str) -> dict:
    from ddarm_idic.core.kinematics import end_effector_position, jacobian
    from ddarm_idic.core.model import load_arm_model

    errors = sorted(set(rec.errors))
    forces = sorted(set(rec.forces))
    commands = sorted((t, tuple(c)) for t, c in rec.commands)
    touching = [t for t, f in forces if f > 0.0 and t >= start_ns]
    contact_ns = touching[0] if touching else None
    before = lambda t: t >= start_ns and (contact_ns is None or t < contact_ns)  # noqa: E731
    join = re.search(r"joined from the arm over ([\d.]+) s", controller_log)
    used = re.search(r"reference first used ([\d.]+) s after its start time", controller_log)
    tracked_from = start_ns
    if late and join and used:  # the path is tracked once the join from the arm has ended
        tracked_from = start_ns + int((float(used.group(1)) + float(join.group(1))) * NS)
    free = [e for t, e in errors if before(t) and t >= tracked_from]
    in_contact = [f for t, f in forces if f > 0.0]
    steps = [max(abs(a - b) for a, b in zip(c1, c0))
             for (t0, c0), (t1, c1) in zip(commands, commands[1:])
             if contact_ns is None or t1 < contact_ns]
    out = {
        "ticks_recorded": len(errors),
        "first_contact_s": (contact_ns - start_ns) / NS if contact_ns else None,
        "max_free_motion_error_mm": max(free) * 1e3 if free else None,
        "p95_free_motion_error_mm": float(np.percentile(free, 95)) * 1e3 if free else None,
        "mean_contact_force_N": float(np.mean(in_contact)) if in_contact else None,
        "peak_contact_force_at_ticks_N": max(in_contact) if in_contact else None,
        "max_command_step_before_contact_Nm": max(steps) if steps else None,
        "join_duration_s": float(join.group(1)) if join else None,
        "reference_first_used_late_s": float(used.group(1)) if used else None,
    }
    m = LATENCY_RE.search(controller_log)
    out["latency_ms"] = {"median": float(m.group(1)), "p99": float(m.group(2)),
                         "max": float(m.group(3))} if m else None
    m = TICK_RE.search(controller_log)
    out["controller_ticks"] = int(m.group(1)) if m else None
    if rec.states:
        arm = load_arm_model()
        names = list(arm.joint_names)
        speeds, independent = [], []
        # the contact from the driver's own states (x beyond the wall), not the next tick's force
        for stamp, msg_names, pos, _ in sorted(rec.states):
            if stamp >= start_ns:
                q = np.array(pos)[[msg_names.index(n) for n in names]]
                if end_effector_position(arm, q)[0] > WALL_X:
                    contact_ns = stamp
                    break
        out["first_contact_from_driver_states_s"] = ((contact_ns - start_ns) / NS
                                                     if contact_ns else None)
        for stamp, msg_names, pos, vel in rec.states:
            if contact_ns is not None and stamp >= contact_ns:
                continue
            idx = [msg_names.index(n) for n in names]
            q, dq = np.array(pos)[idx], np.array(vel)[idx]
            speeds.append(float(np.linalg.norm(jacobian(arm, q) @ dq)))
            if stamp >= tracked_from and before(stamp):
                x_d = path.sample((stamp - start_ns) / NS)[0]
                independent.append(float(np.linalg.norm(x_d - end_effector_position(arm, q))))
        out["peak_speed_before_contact_m_s"] = max(speeds) if speeds else None
        out["max_free_motion_error_from_driver_states_mm"] = (max(independent) * 1e3
                                                              if independent else None)
        out["driver_states_recorded"] = len(rec.states)
    return out


def lockstep_reference() -> dict:
    """The same figures of the ROS-free core closed loop (lockstep-equivalent), for scale."""
    from ddarm_idic.core.model import load_arm_model
    from ddarm_idic.core.scenario import ScenarioConfig, run_scenario

    result = run_scenario(load_arm_model(), ScenarioConfig())
    f = np.linalg.norm(result.f, axis=1)
    return {"max_free_motion_error_mm": result.max_free_motion_error() * 1e3,
            "mean_contact_force_N": float(f[f > 0].mean())}


def main(argv=None):
    from bench.common import summary, write_result
    from bench.procs import bench_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--driver", choices=("fake", "simulator"), default="fake")
    parser.add_argument("--lead", type=float, default=3.0)
    parser.add_argument("--late", type=float, default=None)
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--fifo", type=int, nargs=2, default=None, metavar=("DRIVER", "CONTROLLER"),
                        help="SCHED_FIFO priorities (chrt -f) of driver and controller; 0: normal")
    parser.add_argument("--workdir", type=Path, default=Path("/tmp/ddarm_idic_bench_real_arm"))
    parser.add_argument("--driver-arg", action="append", default=[], metavar="NAME:=VALUE",
                        help="a parameter override for the driver (repeatable), "
                             "e.g. integration_rate:=10000.0")
    parser.add_argument("--controller-arg", action="append", default=[], metavar="NAME:=VALUE",
                        help="a parameter override for the controller (repeatable), "
                             "e.g. mode:=timer")
    parser.add_argument("--name", default=None, help="result file name (default from the options)")
    args = parser.parse_args(argv)
    env = bench_env(domain_offset=17)
    runs = []
    for k in range(args.repetitions):
        driver_args = [a for arg in args.driver_arg for a in ("-p", arg)]
        controller_args = [a for arg in args.controller_arg for a in ("-p", arg)]
        figures = run_once(env, args.workdir / f"run{k}", args.driver, args.lead, args.late,
                           fifo=args.fifo, driver_args=driver_args,
                           controller_args=controller_args)
        runs.append(figures)
        print(f"run {k}: " + ", ".join(
            f"{key}={value}" for key, value in figures.items()
            if not isinstance(value, (list, dict)) or key == "latency_ms"), flush=True)
    keys = ("max_free_motion_error_mm", "max_free_motion_error_from_driver_states_mm",
            "p95_free_motion_error_mm", "mean_contact_force_N", "peak_speed_before_contact_m_s",
            "max_command_step_before_contact_Nm")
    payload = {"driver": args.driver, "driver_args": args.driver_arg,
               "controller_args": args.controller_arg, "lead_s": args.lead, "late_s": args.late,
               "fifo": args.fifo, "runs": runs,
               "lockstep_core": lockstep_reference()}
    for key in keys:
        values = [r[key] for r in runs if r.get(key) is not None]
        if values:
            payload[key] = summary(values)
    name = args.name or (f"real_arm_{args.driver}" + ("_late" if args.late is not None else "")
                         + (f"_fifo{args.fifo[0]}_{args.fifo[1]}" if args.fifo else ""))
    path = write_result(name, payload)
    for key in keys:
        if key in payload:
            s = payload[key]
            print(f"{key}: median {s['median']:.4g} (min {s['min']:.4g}, max {s['max']:.4g}, "
                  f"{s['repetitions']} runs)")
    print(f"-> {path}")
    return payload


if __name__ == "__main__":
    main()
