"""`fake_arm_driver`: a stand-in for a ros2_control hardware loop, to try the controller as on a
real arm.

What a ros2_control setup with joint_state_broadcaster, force_torque_sensor_broadcaster
and a JointGroupEffortController does, on the package's arm model (Pinocchio forward
dynamics against the wall of :mod:`ddarm_idic.core.contact`):

* a loop paced to the wall clock at ``rate`` (1 kHz); each cycle, like
  ``read()`` / ``update()`` / ``write()``: the physics is advanced to the current
  wall time (``integration_rate`` steps with the torque held; a late cycle integrates
  the time it missed, the arm never waits), then ``/joint_states`` (every URDF joint
  plus ``extra_joints`` at 0, as a broadcaster publishing a gripper too) and
  ``/force_torque_sensor_broadcaster/wrench`` are published stamped with the physical
  time they describe (system clock), then the newest command of
  ``/effort_controller/commands`` (``joints`` order) is applied from now on;
* the wrench in ``wrench_frame``, in the sensor convention ``ft_convention``
  (``on_sensor``: the force the environment exerts on the sensor, what an F/T sensor
  reports; ``on_environment``: the paper's f) plus a constant ``ft_bias``;
* ``robot_description`` (std_msgs/String, transient local) with the URDF, as
  robot_state_publisher serves it;
* QoS as ros2_control's: reliable, volatile, depth 10 (SystemDefaultsQoS);
* the arm held at the start pose until the first valid command (``hold_until_first_command``,
  as a real arm's brakes or position hold before a controller is active);
* the start pose by the simulator's rule (``runtime/sim_setup.py``): ``initial_joint_positions``,
  or the manipulability optimum at ``initial_ee_position`` and, for a task with orientation
  rows (the Panda's pose task), ``initial_ee_orientation``.

Run with ``use_sim_time: false`` everywhere (no /clock).  With ``duration`` > 0 it
stops after that many wall seconds and logs a one-line ``summary``.  A tool for
trying the controller, not a simulator for results: the package's ``simulator`` is.
"""

from __future__ import annotations

import gc
import math
import sys
import time

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from ddarm_idic.contract import topics as T
from ddarm_idic.contract.fake_arm_driver import FAKE_ARM_PARAMETERS, NODE_NAME
from ddarm_idic.contract.model import joint_order
from ddarm_idic.core.contact import Wall
from ddarm_idic.core.kinematics import frame_rotation
from ddarm_idic.core.model import default_urdf_path
from ddarm_idic.core.simulation import ArmSimulator
from ddarm_idic.runtime.memory_lock import describe_locked, lock_memory
from ddarm_idic.runtime.sim_setup import start_configuration
from ddarm_idic.ros import parameters as P
from ddarm_idic.ros import qos as Q
from ddarm_idic.ros.executors import stop_signalled, stops_on_sigint
from ddarm_idic.ros.rclpy_internal import take

#: A cycle later than this (s) integrates only this much: a process frozen for minutes does
#: not spend minutes catching up.
MAX_CATCH_UP = 1.0


class FakeArmDriver(Node):
    def __init__(self):
        super().__init__(NODE_NAME)
        P.declare_model_parameters(self)
        v = P.declare_specs(self, FAKE_ARM_PARAMETERS)
        P.ParameterValidation.for_specs(self, FAKE_ARM_PARAMETERS).validate_current()
        self.rate, self.duration = v["rate"], v["duration"]
        self.extra_joints = list(v["extra_joints"])
        self.wrench_frame, self.convention = v["wrench_frame"], v["ft_convention"]
        self.bias = np.array(v["ft_bias"], dtype=float)
        P.report_unknown_overrides(self)
        self.arm = arm = P.load_model(self)
        self.command_order = joint_order(arm, self.get_parameter("joints").value)
        try:
            self.wrench_frame_id = arm.frame_id(self.wrench_frame)
            # the simulator's rule (the same seed and objective as before for the planar arm)
            start = start_configuration(arm, {
                **{k: v[k] for k in ("initial_ee_position", "initial_ee_orientation",
                                     "initial_joint_positions")},
                "initial_seed": [], "initial_objective": "manipulability",
                "arm": self.get_parameter("arm").value})
        except ValueError as exc:  # StartPoseError among them
            raise P.StartupError(str(exc)) from None
        self.dt = 1.0 / v["integration_rate"]
        wall = (Wall(position=v["wall_position"], stiffness=v["wall_stiffness"])
                if v["wall_enabled"] else None)
        self.sim = ArmSimulator(arm, wall, start, dt=self.dt)
        self.sim.set_torque(np.zeros(arm.n))
        self.held = bool(v["hold_until_first_command"])  # at the start pose until a command
        self.lock_memory = bool(v["lock_memory"])

        qos = T.SYSTEM_DEFAULT_QOS  # ros2_control's
        self.state_pub = Q.publisher(self, T.JOINT_STATES, qos)
        self.wrench_pub = Q.publisher(self, T.BROADCASTER_WRENCH, qos)
        self.command_sub = Q.subscription(self, T.COMMANDS, self._on_command, qos)
        self._command = None  # the newest valid command since the last write()
        urdf = P.model_choice(self)[0] or str(default_urdf_path())  # urdf_path, or the named arm's
        Q.publisher(self, T.ROBOT_DESCRIPTION).publish(String(data=open(urdf).read()))
        self.state = JointState(name=list(arm.joint_names) + self.extra_joints)
        self.wrench = WrenchStamped()
        self.wrench.header.frame_id = self.wrench_frame
        self.cycles = self.late_cycles = self.commands = self.rejected = 0
        self.max_late = 0.0
        self.max_late_at = 0.0  # s since the loop's start
        self.peak_force = 0.0
        self.get_logger().info(
            f"fake ros2_control arm: {self.rate:g} Hz loop, {v['integration_rate']:g} Hz physics, "
            f"joints {self.state.name}, wrench in {self.wrench_frame} ({self.convention}), wall "
            + (f"at x = {v['wall_position']:g} m" if wall else "disabled"))

    def _on_command(self, msg):
        data = np.asarray(msg.data, dtype=float)
        if data.shape != (self.arm.n,) or not np.isfinite(data).all():
            self.rejected += 1
            self.get_logger().warn(f"rejected command {data.tolist()}", throttle_duration_sec=1.0)
            return
        self._command = data
        self.commands += 1

    def _write_newest_command(self):
        """write(): the newest command (the executor may have taken some while waiting)."""
        while True:
            got = take(self.command_sub, raw=False)
            if got is None:
                break
            self._on_command(got[0])
        if self._command is not None:
            tau = np.empty(self.arm.n)
            tau[self.command_order] = self._command
            self.sim.set_torque(tau)
            self._command = None
            if self.held:
                self.held = False
                self.get_logger().info("first command: the arm moves under the commands from now")

    def _publish(self, stamp_ns):
        sim, arm = self.sim, self.arm
        P.set_stamp(self.state.header.stamp, stamp_ns)
        extra = [0.0] * len(self.extra_joints)
        self.state.position = sim.q.tolist() + extra
        self.state.velocity = sim.dq.tolist() + extra
        self.state.effort = sim.tau.tolist() + extra
        force = sim.contact_force  # base frame, on the environment, whatever the task rows
        self.peak_force = max(self.peak_force, float(np.linalg.norm(force)))
        local = frame_rotation(arm, sim.q, self.wrench_frame_id).T @ force
        if self.convention == "on_sensor":
            local = -local
        values = np.concatenate([local, np.zeros(3)]) + self.bias
        w = self.wrench.wrench
        w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = values.tolist()
        P.set_stamp(self.wrench.header.stamp, stamp_ns)
        self.wrench_pub.publish(self.wrench)
        self.state_pub.publish(self.state)

    def run(self, executor):
        period = 1.0 / self.rate
        mono0, sys0 = time.monotonic(), time.time_ns()
        phys_ns = sys0  # the physical time the simulated arm is at (system clock)
        dt_ns = int(round(self.dt * 1e9))
        next_cycle = mono0
        end = mono0 + self.duration if self.duration > 0 else math.inf
        while rclpy.ok() and next_cycle < end:
            while True:  # serve parameter services while waiting for the cycle
                wait = next_cycle - time.monotonic()
                if wait <= 0.0:
                    break
                executor.spin_once(timeout_sec=wait)
            now = time.monotonic()
            late = now - next_cycle
            if late > period:
                self.late_cycles += 1
            if late > self.max_late:
                self.max_late, self.max_late_at = late, next_cycle - mono0
            now_ns = sys0 + int((now - mono0) * 1e9)
            # read(): the arm has moved on to now under the torque last written
            steps = min((now_ns - phys_ns) // dt_ns, int(MAX_CATCH_UP / self.dt))
            for _ in range(0 if self.held else steps):  # held: the start pose, at rest
                self.sim.step()
            phys_ns = max(phys_ns + steps * dt_ns, now_ns - dt_ns)
            self._publish(phys_ns)  # update(): the broadcasters publish what read() saw
            self._write_newest_command()  # write(): the newest command from now on
            self.cycles += 1
            next_cycle += period
            if next_cycle < now - 0.5:  # hopelessly behind (frozen): do not burst
                next_cycle = now + period

    def summary(self) -> str:
        return (f"summary cycles={self.cycles} late_cycles={self.late_cycles} "
                f"max_late_s={self.max_late:.6f} "
                f"commands={self.commands} rejected_commands={self.rejected} "
                f"peak_contact_force_N={self.peak_force:.6g} "
                f"max_late_at_s={self.max_late_at:.3f}")


@stops_on_sigint
def main(args=None) -> int:
    try:
        rclpy.init(args=args)
    except Exception as exc:
        print(f"{NODE_NAME}: error: {P.first_line(exc)}", file=sys.stderr)
        return 2
    node, code = None, 0
    try:
        node = FakeArmDriver()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        gc.freeze()  # keep the collector's full passes over the set-up objects out of the loop
        if node.lock_memory:
            why = lock_memory()
            if why is None:
                node.get_logger().info(f"memory locked (mlockall): {describe_locked()}")
            else:
                node.get_logger().warn(f"lock_memory: {why}; running unlocked")
        node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except P.StartupError as exc:
        print(f"{NODE_NAME}: error: {exc}", file=sys.stderr)
        code = 2
    except Exception:
        if rclpy.ok() and not stop_signalled():
            raise
    finally:
        if node is not None:
            print(f"[{NODE_NAME}] {node.summary()}", file=sys.stderr, flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
