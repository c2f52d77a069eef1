"""`python -m ddarm_idic.bag.core_bag OUT`: the paper scenario from the ROS-free core, as a bag.

The closed loop of :mod:`ddarm_idic.core.scenario` (IDIC at 250 Hz, or another law of
:data:`ddarm_idic.core.laws.LAWS` with ``--law``; 25 kHz integration, the wall at
x = 0.65 m), written as the nodes would publish it (docs/interfaces.md):
per integration step k the WrenchStamped (in ``ee_link``) then the JointState, both
stamped t_k = k * 40 us; at every control tick ``/clock``, the command and the
controller state topics; ``/idic/reference`` once at the start, sampled at 250 Hz.
Bag timestamps are the sim time of publication.  It gives the analysis a bag with
known content without DDS, and is a reference to compare node runs with.

Messages are serialized once with the Jazzy typestore and then patched in place (stamp
and values at offsets found from a template), which keeps 25 kHz writing cheap.
"""

from __future__ import annotations

import argparse
import shutil
import struct
import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.initial import initial_configuration
from ddarm_idic.core.kinematics import frame_rotation
from ddarm_idic.core.laws import LAWS, ImpedanceGains, TaskReference, check_law
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator
from ddarm_idic.core.trajectory import CirclePath
from ddarm_idic.bag.files import BAG_VERSION, check_output_path, jazzy_typestore, storage_plugin
from ddarm_idic.contract import topics as contract

NS = 1_000_000_000
_INF = QosTime(sec=9223372036, nsec=854775807)


def _qos(transient_local=False) -> Qos:
    return Qos(
        history=QosHistory.UNKNOWN, depth=0, reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=_INF, lifespan=_INF, liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INF, avoid_ros_namespace_conventions=False,
    )


class _Template:
    """A serialized message whose float64 fields and stamp are patched in place.

    ``values`` are unique sentinels placed in the template; their byte offsets are found
    in the serialized bytes, so no CDR layout is hard-coded.
    """

    def __init__(self, store, msg, msgtype, sentinels):
        self.data = bytes(store.serialize_cdr(msg, msgtype))
        self.endian = "<" if self.data[1] & 1 else ">"
        self.offsets = []
        for value in sentinels:
            offset = self.data.find(struct.pack(self.endian + "d", value))
            if offset < 0:
                raise RuntimeError(f"sentinel {value} not found in the serialized {msgtype}")
            self.offsets.append(offset)
        self._fmt_stamp = self.endian + "iI"

    def make(self, stamp_ns, values) -> bytes:
        buf = bytearray(self.data)
        struct.pack_into(self._fmt_stamp, buf, 4, stamp_ns // NS, stamp_ns % NS)
        fmt = self.endian + "d"
        for offset, value in zip(self.offsets, values):
            struct.pack_into(fmt, buf, offset, value)
        return bytes(buf)


def _sentinels(count, base):
    return [base + 1e-9 * (i + 1) for i in range(count)]


def write_core_bag(
    outputs: dict,
    duration: float = 6.0,
    start_delay: float = 0.0,
    control_rate: float = 250.0,
    substeps: int = 100,
    reference_rate: float = 250.0,
    wrench_frame: str = "ee_link",
    law: str = "idic",
) -> dict:
    """Run the core scenario and write it to every bag in ``outputs`` ({path: storage}).

    The path starts at ``start_delay`` s of sim time; the run lasts ``start_delay +
    duration`` s; the controller runs ``law`` (:data:`ddarm_idic.core.laws.LAWS`).  Returns
    the message counts per topic.
    """
    check_law(law)
    store = jazzy_typestore()
    T = store.types
    arm = load_arm_model()
    path = CirclePath(duration=duration)
    gains = ImpedanceGains()
    q0 = initial_configuration(arm, x0=path.start, kappa=gains.kappa)
    dt = 1.0 / (control_rate * substeps)
    dt_ns = int(round(dt * NS))
    sim = ArmSimulator(arm, Wall(), q0, dt=dt)
    controller = IdicController(arm, gains, law=law)
    frame_id = arm.frame_id(wrench_frame)
    n = arm.n
    start_ns = int(round(start_delay * NS))

    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vector3 = T["geometry_msgs/msg/Vector3"]
    zero_time = Time(sec=0, nanosec=0)
    js = _Template(store, T["sensor_msgs/msg/JointState"](
        header=Header(stamp=zero_time, frame_id=""), name=list(arm.joint_names),
        position=np.array(_sentinels(n, 1.0)), velocity=np.array(_sentinels(n, 2.0)),
        effort=np.array(_sentinels(n, 3.0))), "sensor_msgs/msg/JointState", _sentinels(n, 1.0)
        + _sentinels(n, 2.0) + _sentinels(n, 3.0))

    def wrench_template(frame):
        return _Template(store, T["geometry_msgs/msg/WrenchStamped"](
            header=Header(stamp=zero_time, frame_id=frame),
            wrench=T["geometry_msgs/msg/Wrench"](force=Vector3(*_sentinels(3, 4.0)),
                                                 torque=Vector3(x=0.0, y=0.0, z=0.0))),
            "geometry_msgs/msg/WrenchStamped", _sentinels(3, 4.0))

    wrench = wrench_template(wrench_frame)
    contact = wrench_template(arm.base_frame)
    error = _Template(store, T["geometry_msgs/msg/Vector3Stamped"](
        header=Header(stamp=zero_time, frame_id=arm.base_frame),
        vector=Vector3(*_sentinels(3, 5.0))),
        "geometry_msgs/msg/Vector3Stamped", _sentinels(3, 5.0))

    def array(values):
        return bytes(store.serialize_cdr(T["std_msgs/msg/Float64MultiArray"](
            layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0),
            data=np.asarray(values, dtype=float)), "std_msgs/msg/Float64MultiArray"))

    def scalar(value):
        return bytes(store.serialize_cdr(T["std_msgs/msg/Float64"](data=float(value)),
                                         "std_msgs/msg/Float64"))

    def clock(ns):
        return bytes(store.serialize_cdr(T["rosgraph_msgs/msg/Clock"](
            clock=Time(sec=ns // NS, nanosec=ns % NS)), "rosgraph_msgs/msg/Clock"))

    # the reference as the trajectory node publishes it
    Tr, Tw = T["geometry_msgs/msg/Transform"], T["geometry_msgs/msg/Twist"]
    points = []
    for i in range(int(round(duration * reference_rate)) + 1):
        t = i / reference_rate
        x, dx, ddx = path.sample(t)
        points.append(T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[Tr(translation=Vector3(x=x[0], y=x[1], z=0.0),
                           rotation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))],
            velocities=[Tw(linear=Vector3(x=dx[0], y=dx[1], z=0.0),
                           angular=Vector3(x=0.0, y=0.0, z=0.0))],
            accelerations=[Tw(linear=Vector3(x=ddx[0], y=ddx[1], z=0.0),
                              angular=Vector3(x=0.0, y=0.0, z=0.0))],
            time_from_start=T["builtin_interfaces/msg/Duration"](*divmod(int(round(t * NS)), NS))))
    reference = bytes(store.serialize_cdr(T["trajectory_msgs/msg/MultiDOFJointTrajectory"](
        header=Header(stamp=Time(sec=start_ns // NS, nanosec=start_ns % NS),
                      frame_id=arm.base_frame),
        joint_names=["ee"], points=points), "trajectory_msgs/msg/MultiDOFJointTrajectory"))

    c = contract
    recorded = (c.JOINT_STATES, c.WRENCH, c.COMMANDS, c.REFERENCE, c.TASK_ERROR, c.NULL_VELOCITY,
                c.NULL_VELOCITY_REFERENCE, c.MANIPULABILITY, c.CONTACT_FORCE, c.CLOCK)
    # (name, type, latched): the offered QoS written is volatile but for the path's
    topics = [(t.name, t.type, t is contract.REFERENCE) for t in recorded]
    writers, conns = [], []
    for out, storage in outputs.items():
        w = Writer(check_output_path(out), version=BAG_VERSION,
                   storage_plugin=storage_plugin(storage))
        w.open()
        writers.append(w)
        conns.append({name: w.add_connection(name, msgtype, typestore=store,
                                             offered_qos_profiles=[_qos(latched)])
                      for name, msgtype, latched in topics})
    counts = {name: 0 for name, _, _ in topics}

    def write(topic, stamp, data):
        counts[topic] += 1
        for w, c in zip(writers, conns):
            w.write(c[topic], stamp, data)

    try:
        write(contract.REFERENCE.name, 0, reference)
        ticks = int(round((start_delay + duration) * control_rate))
        k = 0
        for tick in range(ticks + 1):
            t_ns = k * dt_ns
            # the tick state (the simulator publishes it, then /clock, then waits)
            _publish_state(write, wrench, js, arm, sim, frame_id, t_ns)
            write(contract.CLOCK.name, t_ns, clock(t_ns))
            if tick == ticks:
                break
            x_d, dx_d, ddx_d = path.sample((t_ns - start_ns) / NS)
            out = controller.compute(sim.q, sim.dq, sim.force, TaskReference(x_d, dx_d, ddx_d))
            write(contract.COMMANDS.name, t_ns, array(out.tau))
            e3 = np.zeros(3)
            e3[arm.task_axes] = out.e
            write(contract.TASK_ERROR.name, t_ns, error.make(t_ns, e3))
            write(contract.NULL_VELOCITY.name, t_ns, array(out.dx_N))
            write(contract.NULL_VELOCITY_REFERENCE.name, t_ns, array(out.dx_Nd))
            write(contract.MANIPULABILITY.name, t_ns, scalar(out.manipulability))
            f3 = np.zeros(3)
            f3[arm.task_axes] = out.f
            write(contract.CONTACT_FORCE.name, t_ns, contact.make(t_ns, f3))
            sim.set_torque(out.tau)
            for i in range(substeps):
                sim.step()
                k += 1
                if i < substeps - 1:  # the last step is the next tick state
                    _publish_state(write, wrench, js, arm, sim, frame_id, k * dt_ns)
    finally:
        for w in writers:
            w.close()
    return counts


def _publish_state(write, wrench, js, arm, sim, frame_id, t_ns):
    """WrenchStamped (in the sensor frame) then JointState for the simulator's current step."""
    f3 = np.zeros(3)
    f3[arm.task_axes] = sim.force
    f_frame = frame_rotation(arm, sim.q, frame_id).T @ f3  # base -> sensor frame
    write(contract.WRENCH.name, t_ns, wrench.make(t_ns, f_frame))
    write(contract.JOINT_STATES.name, t_ns, js.make(t_ns, np.concatenate((sim.q, sim.dq, sim.tau))))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="bag folder to create")
    parser.add_argument("--storage", default="mcap", choices=["mcap", "sqlite3"])
    parser.add_argument("--duration", type=float, default=6.0, help="s of the circle path")
    parser.add_argument("--start-delay", type=float, default=0.0, help="s of rest before the path")
    parser.add_argument("--law", default="idic", choices=LAWS, help="control law (default idic)")
    args = parser.parse_args(argv)
    try:
        counts = write_core_bag({args.out: args.storage}, args.duration, args.start_delay,
                                law=args.law)
    except ValueError as exc:
        print(f"core_bag: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {sum(counts.values())} messages to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())


def core_bags(folder) -> dict:
    """{"mcap": path, "sqlite3": path}: the core scenario bags in ``folder``, written once.

    Both come from the same run; a marker file records that writing finished, so a later
    call (another test module) reuses them.
    """
    folder = Path(folder)
    bags = {"mcap": folder / "core_mcap", "sqlite3": folder / "core_sqlite3"}
    done = folder / "core_bags.done"
    if not done.exists():
        folder.mkdir(parents=True, exist_ok=True)
        for path in bags.values():
            if path.exists():  # an interrupted earlier attempt
                shutil.rmtree(path)
        write_core_bag({path: storage for storage, path in bags.items()})
        done.touch()
    return bags
