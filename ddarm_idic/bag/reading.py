"""Read a run's rosbag2 bag (MCAP or sqlite3, any writer) into numpy arrays, ROS-free.

Only the topics of the package's contract are used (docs/interfaces.md), so a bag from
``ros2 bag record`` on a real arm works as well as one from the ``recorder`` node:

* ``/joint_states`` (required): header stamps, positions, velocities, efforts in the
  URDF's joint order (matched by name).  The 25 kHz stream is decimated while reading to
  one state per ``period`` of header time (states re-published with the same stamp by the
  lockstep simulator are dropped): only those are deserialized.
* ``/ft_sensor/wrench`` (optional): every sample's stamp and force, in its ``frame_id``.
* ``/idic/reference`` (required for desired values): every message.
* ``/effort_controller/commands`` and the controller state topics (optional).

A progress bar on stderr shows long reads.  :func:`read_run` returns a :class:`RunData`.
"""

from __future__ import annotations

import json
import struct
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from rosbags.highlevel import AnyReader

from ddarm_idic.bag.files import jazzy_typestore
from ddarm_idic.contract import topics as T

#: the topics a run is read from (contract/topics.py), by name
_READ = (T.JOINT_STATES, T.WRENCH, T.REFERENCE, T.COMMANDS, T.TASK_ERROR, T.NULL_VELOCITY,
         T.NULL_VELOCITY_REFERENCE, T.MANIPULABILITY, T.CONTACT_FORCE, T.ORIENTATION_ERROR)
(JOINT_STATES, WRENCH, REFERENCE, COMMANDS, TASK_ERROR, NULL_VELOCITY, NULL_VELOCITY_REFERENCE,
 MANIPULABILITY, CONTACT_FORCE, ORIENTATION_ERROR) = (topic.name for topic in _READ)
EXPECTED_TYPES = {topic.name: topic.type for topic in _READ}


class BagReadError(RuntimeError):
    """The bag cannot be read or lacks what the analysis needs."""


class ProgressBar:
    """A text progress bar on stderr: redrawn in place on a terminal, a line per 10 % else."""

    def __init__(self, total: int, label: str = "reading", stream=None, width: int = 30,
                 enabled: bool = True):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.count = 0
        self._next = 0
        self._step = max(self.total // (200 if self.tty else 10), 1)
        self._start = time.monotonic()
        self._drawn = -1

    def update(self, n: int = 1) -> None:
        self.count += n
        if self.enabled and self.count >= self._next:
            self._next = self.count + self._step
            self._draw()

    def _draw(self, end: str = "") -> None:
        frac = min(self.count / self.total, 1.0)
        filled = int(round(frac * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        text = (f"{self.label} [{bar}] {100 * frac:5.1f}% {self.count}/{self.total} messages "
                f"{time.monotonic() - self._start:5.1f} s")
        if self.tty:
            self.stream.write("\r" + text + end)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self._drawn = self.count

    def close(self) -> None:
        """Draw the final state (unless a line just showed it)."""
        if self.enabled and (self.tty or self._drawn != self.count):
            self._draw(end="\n" if self.tty else "")


@dataclass
class Series:
    """Samples of one topic: time (ns; header stamp when the message has one) and values."""

    t: np.ndarray
    values: np.ndarray


@dataclass
class Reference:
    """One /idic/reference message: start stamp, point times (s), positions/velocities/accelerations
    (K, 3); the rotations (K, 4: quaternions x, y, z, w) and angular velocities/accelerations
    (K, 3)."""

    received_ns: int
    start_ns: int
    frame_id: str
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    quaternions: np.ndarray | None = None
    angular_velocities: np.ndarray | None = None
    angular_accelerations: np.ndarray | None = None


@dataclass
class RunData:
    """What the analysis takes from a bag."""

    path: Path
    storage: str
    joint_names: list
    t: np.ndarray  # (N,) ns, decimated JointState header stamps
    q: np.ndarray  # (N, n)
    dq: np.ndarray  # (N, n)
    effort: np.ndarray | None  # (N, n) or None when the states carry no efforts
    joint_state_count: int  # every /joint_states message in the bag
    joint_state_span_ns: tuple  # (first, last) header stamp over all of them
    wrench_t: np.ndarray  # (M,) ns
    wrench_force: np.ndarray  # (M, 3) in wrench_frame
    wrench_frame: str
    references: list = field(default_factory=list)
    commands: Series | None = None
    controller: dict = field(default_factory=dict)  # topic -> Series
    counts: dict = field(default_factory=dict)  # topic -> messages in the bag
    recorder_summary: dict | None = None


def _stamp_reader(raw: bytes):
    """'<iI' or '>iI' for the header stamp at the start of a CDR message (byte 1 = endianness)."""
    return "<iI" if raw[1] & 1 else ">iI"


def header_stamp_ns(raw) -> int:
    """Header stamp (ns) of a serialized message that starts with std_msgs/Header."""
    sec, nsec = struct.unpack_from(_stamp_reader(raw), raw, 4)
    return sec * 1_000_000_000 + nsec


def wrench_from_cdr(raw):
    """(stamp ns, frame_id, (fx, fy, fz)) of a serialized geometry_msgs/WrenchStamped.

    CDR: 4-byte encapsulation, stamp (int32, uint32), frame_id (uint32 length with the NUL,
    bytes), then the wrench's float64s aligned to 8 from the end of the encapsulation.
    """
    endian = "<" if raw[1] & 1 else ">"
    sec, nsec, length = struct.unpack_from(endian + "iII", raw, 4)
    end = 16 + length
    start = 4 + ((end - 4 + 7) & ~7)
    frame = bytes(raw[16:end - 1]).decode()
    force = struct.unpack_from(endian + "3d", raw, start)
    return sec * 1_000_000_000 + nsec, frame, force


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def read_recorder_summary(path: Path) -> dict | None:
    """The ``ddarm_idic.recorder`` summary from metadata.yaml custom_data, if the bag has one."""
    meta = path / "metadata.yaml" if path.is_dir() else None
    if meta is None or not meta.is_file():
        return None
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        text = (info.get("custom_data") or {}).get("ddarm_idic.recorder")
        return json.loads(text) if text else None
    except Exception:  # metadata from another writer: no summary
        return None


def read_run(path, joint_names, period: float = 1e-3, progress: bool = True) -> RunData:
    """Read the bag at ``path``; JointStates decimated to one per ``period`` s of header time.

    ``joint_names`` is the URDF's joint order; the JointState columns are matched by name
    (a state without names must have exactly these joints in this order).
    """
    path = Path(path)
    if not path.exists():
        raise BagReadError(f"bag '{path}' does not exist")
    try:
        reader = AnyReader([path], default_typestore=jazzy_typestore())
        reader.open()
    except Exception as exc:
        raise BagReadError(f"cannot open bag '{path}': {exc}") from exc
    try:
        return _read(reader, path, list(joint_names), period, progress)
    finally:
        reader.close()


def _read(reader, path, joint_names, period, progress) -> RunData:
    counts = {}
    for conn in reader.connections:
        counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
    wanted = []
    for conn in reader.connections:
        expected = EXPECTED_TYPES.get(conn.topic)
        if expected is None:
            continue
        if conn.msgtype != expected:
            raise BagReadError(f"topic '{conn.topic}' has type {conn.msgtype}, expected {expected}")
        wanted.append(conn)
    if not any(c.topic == JOINT_STATES for c in wanted):
        raise BagReadError(f"bag '{path}' has no {JOINT_STATES} (topics: {sorted(counts)})")
    storage = "sqlite3" if any(path.glob("*.db3")) or path.suffix == ".db3" else "mcap"

    deserialize = reader.deserialize
    min_step = int(round(0.99 * period * 1e9))  # a little below the period: jittery stamps
    last_kept = None
    js_t, js_q, js_dq, js_effort = [], [], [], []
    js_count, js_first, js_last = 0, None, None
    column_order = None
    w_t, w_f, w_frame = [], [], None
    wrench_fast = None  # decided on the first wrench: raw parsing agrees with rosbags
    references = []
    cmd_t, cmd_v = [], []
    ctrl = {TASK_ERROR: ([], []), ORIENTATION_ERROR: ([], []), NULL_VELOCITY: ([], []),
            NULL_VELOCITY_REFERENCE: ([], []), MANIPULABILITY: ([], []), CONTACT_FORCE: ([], [])}

    bar = ProgressBar(sum(c.msgcount for c in wanted), label=f"reading {path.name}",
                      enabled=progress)
    for conn, bag_ns, raw in reader.messages(connections=wanted):
        bar.update()
        topic = conn.topic
        if topic == JOINT_STATES:
            stamp = header_stamp_ns(raw)
            js_count += 1
            js_first = stamp if js_first is None else min(js_first, stamp)
            js_last = stamp if js_last is None else max(js_last, stamp)
            if last_kept is not None and stamp - last_kept < min_step:
                continue  # decimated, or a re-published state (same stamp)
            msg = deserialize(raw, conn.msgtype)
            if column_order is None:
                column_order = _columns(list(msg.name), joint_names)
            elif list(msg.name) and len(msg.name) != len(column_order):
                raise BagReadError(f"{JOINT_STATES} changed its joints to {list(msg.name)}")
            q = np.asarray(msg.position, dtype=float)
            if q.size != len(joint_names):
                raise BagReadError(f"{JOINT_STATES} at {stamp} ns has {q.size} positions, "
                                   f"the URDF {len(joint_names)} joints")
            dq = np.asarray(msg.velocity, dtype=float)
            if dq.size != q.size:
                raise BagReadError(f"{JOINT_STATES} at {stamp} ns has no velocities: x' and x_N' "
                                   "need them")
            effort = np.asarray(msg.effort, dtype=float)
            last_kept = stamp
            js_t.append(stamp)
            js_q.append(q[column_order])
            js_dq.append(dq[column_order])
            js_effort.append(effort[column_order] if effort.size == q.size else None)
        elif topic == WRENCH:
            if wrench_fast is None:
                msg = deserialize(raw, conn.msgtype)
                f = msg.wrench.force
                try:
                    wrench_fast = wrench_from_cdr(raw) == (_stamp(msg), msg.header.frame_id,
                                                           (f.x, f.y, f.z))
                except (struct.error, UnicodeDecodeError):
                    wrench_fast = False
            if wrench_fast:
                stamp, frame, force = wrench_from_cdr(raw)
            else:
                msg = deserialize(raw, conn.msgtype)
                stamp, frame = _stamp(msg), msg.header.frame_id
                force = (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z)
            if w_frame is None:
                w_frame = frame
            elif frame != w_frame:
                raise BagReadError(f"{WRENCH} changes frame from '{w_frame}' to '{frame}'")
            w_t.append(stamp)
            w_f.append(force)
        elif topic == REFERENCE:
            references.append(_reference(deserialize(raw, conn.msgtype), bag_ns))
        elif topic == COMMANDS:
            cmd_t.append(bag_ns)
            cmd_v.append(list(deserialize(raw, conn.msgtype).data))
        elif topic in ctrl:
            msg = deserialize(raw, conn.msgtype)
            times, values = ctrl[topic]
            if topic in (TASK_ERROR, ORIENTATION_ERROR):
                times.append(_stamp(msg))
                values.append((msg.vector.x, msg.vector.y, msg.vector.z))
            elif topic == CONTACT_FORCE:
                times.append(_stamp(msg))
                values.append((msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z))
            elif topic == MANIPULABILITY:
                times.append(bag_ns)
                values.append((msg.data,))
            else:
                times.append(bag_ns)
                values.append(list(msg.data))
    bar.close()

    if not js_t:
        raise BagReadError(f"bag '{path}' has no {JOINT_STATES} messages")
    order = np.argsort(np.asarray(js_t), kind="stable")
    efforts = None
    if all(e is not None for e in js_effort):
        efforts = np.asarray(js_effort)[order]
    w_order = np.argsort(np.asarray(w_t, dtype=np.int64), kind="stable")
    controller = {}
    for topic, (times, values) in ctrl.items():
        if times and len({len(v) for v in values}) == 1:
            controller[topic] = Series(np.asarray(times, dtype=np.int64),
                                       np.asarray(values, dtype=float))
    commands = None
    if cmd_t and len({len(v) for v in cmd_v}) == 1:
        commands = Series(np.asarray(cmd_t, dtype=np.int64), np.asarray(cmd_v, dtype=float))
    return RunData(
        path=path,
        storage=storage,
        joint_names=joint_names,
        t=np.asarray(js_t, dtype=np.int64)[order],
        q=np.asarray(js_q)[order],
        dq=np.asarray(js_dq)[order],
        effort=efforts,
        joint_state_count=js_count,
        joint_state_span_ns=(js_first, js_last),
        wrench_t=np.asarray(w_t, dtype=np.int64)[w_order],
        wrench_force=np.asarray(w_f, dtype=float).reshape(-1, 3)[w_order],
        wrench_frame=w_frame or "",
        references=sorted(references, key=lambda r: r.received_ns),
        commands=commands,
        controller=controller,
        counts=counts,
        recorder_summary=read_recorder_summary(path),
    )


def _columns(names, joint_names):
    """Indices that put a JointState's columns in ``joint_names`` order."""
    if not names:
        return np.arange(len(joint_names))
    missing = [j for j in joint_names if j not in names]
    if missing:
        raise BagReadError(f"{JOINT_STATES} has joints {names}; the URDF's {missing} are missing")
    return np.array([names.index(j) for j in joint_names])


def _reference(msg, bag_ns) -> Reference:
    if not msg.points:
        raise BagReadError(f"{REFERENCE} message at {bag_ns} ns has no points")
    times, pos, vel, acc, quat, ang_v, ang_a = [], [], [], [], [], [], []
    nan3 = (np.nan,) * 3
    for point in msg.points:
        if not point.transforms:
            raise BagReadError(f"{REFERENCE} point without a transform")
        tr, rot = point.transforms[0].translation, point.transforms[0].rotation
        times.append(point.time_from_start.sec + 1e-9 * point.time_from_start.nanosec)
        pos.append((tr.x, tr.y, tr.z))
        quat.append((rot.x, rot.y, rot.z, rot.w))
        v = point.velocities[0] if point.velocities else None
        a = point.accelerations[0] if point.accelerations else None
        vel.append((v.linear.x, v.linear.y, v.linear.z) if v is not None else nan3)
        acc.append((a.linear.x, a.linear.y, a.linear.z) if a is not None else nan3)
        ang_v.append((v.angular.x, v.angular.y, v.angular.z) if v is not None else nan3)
        ang_a.append((a.angular.x, a.angular.y, a.angular.z) if a is not None else nan3)
    return Reference(
        received_ns=int(bag_ns),
        start_ns=_stamp(msg),
        frame_id=msg.header.frame_id,
        times=np.asarray(times),
        positions=np.asarray(pos),
        velocities=np.asarray(vel),
        accelerations=np.asarray(acc),
        quaternions=np.asarray(quat),
        angular_velocities=np.asarray(ang_v),
        angular_accelerations=np.asarray(ang_a),
    )
