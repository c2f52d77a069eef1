"""Helpers for the ReferenceSource tests (no tests here): the planar arm and the Panda pose task,
their reference paths as the controller receives them, a 250 Hz tick loop."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ddarm_idic.core.kinematics import end_effector_pose
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.robots import PANDA_READY, load_named_arm
from ddarm_idic.core.trajectory import CirclePath, SpatialCircle
from ddarm_idic.runtime.pose_reference import PoseReference, SampledRotation
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner
from ddarm_idic.runtime.reference_source import ReferenceSource
from ddarm_idic.runtime.target_stream import StreamLimits, TargetStream
from ddarm_idic.runtime.task_targets import TaskTargets, joiner_dimension

DT_NS = 4_000_000
DT = DT_NS * 1e-9
LIMITS = StreamLimits(velocity=(0.25, 1.0), acceleration=(1.0, 4.0), jerk=(10.0, 40.0))
#: The planar arm near the paper's start x ~ (0.2, 0), at rest.
Q_PLANAR = np.array([1.4265, -2.1990, -1.1685])
Q_PANDA = np.array(PANDA_READY)


def planar():
    return load_arm_model()


def panda():
    return load_named_arm("panda", "pose")


def make_source(arm, limits=LIMITS, timeout=0.1, base_frame=None):
    targets = TaskTargets(arm, ReferenceJoiner(joiner_dimension(arm)))
    return ReferenceSource(targets, TargetStream(arm.task_axes, limits, timeout),
                           base_frame or arm.base_frame)


def circle_reference(path=None):
    """The paper's circle as /idic/reference points (250 Hz)."""
    path = path or CirclePath()
    times = np.arange(0.0, path.duration + 1e-9, DT)
    s = [path.sample(t) for t in times]
    return SampledReference(times, *(np.array([p[j] for p in s]) for j in range(3)))


def panda_circle_reference(arm, q=Q_PANDA, radius=0.05, duration=3.0):
    """A pose reference: a circle through the arm's position at q, the hand turning 0.3 rad."""
    p, R = end_effector_pose(arm, q)
    end = np.asarray(pin.exp3(np.array([0.0, 0.0, 0.3]))) @ R
    path = SpatialCircle(center=tuple(p - (0.0, 0.0, radius)), normal=(1.0, 0.0, 0.0),
                         radius=radius, duration=duration, zero_direction=(0.0, 0.0, 1.0),
                         orientation=R, end_orientation=end)
    times = np.arange(0.0, duration + 1e-9, DT)
    poses = [path.sample_pose(t) for t in times]
    position = SampledReference(times, [x[0] for x in poses], [x[2][:3] for x in poses],
                                [x[3][:3] for x in poses])
    rotation = SampledRotation(times, [x[1] for x in poses], [x[2][3:] for x in poses],
                               [x[3][3:] for x in poses])
    return PoseReference(position, rotation, 6)


def run(source, q, ticks, events=None, dq=None):
    """Sample ticks 0 .. ticks - 1 with the arm held at q; ``events[k](source)`` runs before
    tick k.  Returns the TaskReferences and {tick: SourceSwitch}."""
    dq = np.zeros(len(q)) if dq is None else dq
    events = events or {}
    refs, switches = [], {}
    for k in range(ticks):
        if k in events:
            events[k](source)
        ref, _, _, switch, _ = source.sample(k * DT_NS, q, dq)
        refs.append(ref)
        if switch is not None:
            switches[k] = switch
    return refs, switches
