"""`analyze` refuses what it cannot analyse with a clear message and exit code 2."""

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from ddarm_idic.cli import analyze

STORE = get_typestore(Stores.ROS2_JAZZY)


def small_bag(path, with_reference=True, names=("joint1", "joint2", "joint3"), velocities=True):
    T = STORE.types
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    js = writer.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=STORE)
    for k in range(50):
        msg = T["sensor_msgs/msg/JointState"](
            header=Header(stamp=Time(sec=0, nanosec=k * 1_000_000), frame_id=""), name=list(names),
            position=np.array([1.2, -2.0, -1.6])[: len(names)],
            velocity=np.zeros(len(names) if velocities else 0), effort=np.zeros(0))
        writer.write(js, k * 1_000_000, STORE.serialize_cdr(msg, "sensor_msgs/msg/JointState"))
    if with_reference:
        ref = writer.add_connection("/idic/reference", "trajectory_msgs/msg/MultiDOFJointTrajectory",
                                    typestore=STORE)
        V3 = T["geometry_msgs/msg/Vector3"]
        point = T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[T["geometry_msgs/msg/Transform"](
                translation=V3(x=0.2, y=0.0, z=0.0),
                rotation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))],
            velocities=[], accelerations=[],
            time_from_start=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0))
        msg = T["trajectory_msgs/msg/MultiDOFJointTrajectory"](
            header=Header(stamp=Time(sec=0, nanosec=0), frame_id="base_link"), joint_names=["ee"],
            points=[point])
        writer.write(ref, 0, STORE.serialize_cdr(msg, "trajectory_msgs/msg/MultiDOFJointTrajectory"))
    writer.close()
    return path


def run(capsys, *argv):
    code = analyze.main([*map(str, argv), "--quiet"])
    return code, capsys.readouterr().err


def test_missing_bag(tmp_path, capsys):
    code, err = run(capsys, tmp_path / "nope", "--out", tmp_path / "out")
    assert code == 2 and "does not exist" in err
    assert not (tmp_path / "out").exists()


def test_bag_without_joint_states(tmp_path, capsys):
    writer = Writer(tmp_path / "b", version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    writer.add_connection("/chatter", "std_msgs/msg/String", typestore=STORE)
    writer.close()
    code, err = run(capsys, tmp_path / "b", "--out", tmp_path / "out")
    assert code == 2 and "/joint_states" in err and "/chatter" in err


def test_bag_without_reference(tmp_path, capsys):
    code, err = run(capsys, small_bag(tmp_path / "b", with_reference=False), "--out", tmp_path / "out")
    assert code == 2 and "/idic/reference" in err


def test_joint_names_that_do_not_match_the_urdf(tmp_path, capsys):
    bag = small_bag(tmp_path / "b", names=("shoulder", "elbow", "wrist"))
    code, err = run(capsys, bag, "--out", tmp_path / "out")
    assert code == 2 and "joint1" in err and "shoulder" in err


def test_states_without_velocities(tmp_path, capsys):
    code, err = run(capsys, small_bag(tmp_path / "b", velocities=False), "--out", tmp_path / "out")
    assert code == 2 and "velocities" in err


@pytest.mark.parametrize("option", [["--rate", "0"], ["--kappa", "-1"], ["--task-axes", "x,q"]])
def test_bad_options(tmp_path, capsys, option):
    code, err = run(capsys, small_bag(tmp_path / "b"), "--out", tmp_path / "out", *option)
    assert code == 2 and err.startswith("analyze: ")


def test_minimal_bag_without_wrench_or_velocities_in_the_reference_is_analysed(tmp_path, capsys):
    """Only joint states and a one-point reference: panels still drawn, force metrics empty."""
    code, err = run(capsys, small_bag(tmp_path / "b"), "--out", tmp_path / "out")
    assert code == 0, err
    assert (tmp_path / "out" / "fig3f_contact_force.png").is_file()
