"""The nodes that read the clock follow /clock by default, and an explicit use_sim_time still wins.

declare_use_sim_time re-declares rclpy's use_sim_time with the node's own default; the
override from the command line or a parameter file (also a ``/**`` wildcard section, as
launch files write) must be what the node ends up with, and the node's clock must really
switch (rclpy's time source acts on the declaration).  In-process nodes, no DDS traffic.
"""

import pytest
from rclpy.node import Node

from ddarm_idic.ros import parameters as P
from ddarm_idic.nodes.trajectory import TrajectoryNode


class WallDefaultNode(Node):
    """A node whose own default is wall time (as the simulator's, the clock source)."""

    default = False

    def __init__(self, **kwargs):
        super().__init__("wall_default", **kwargs)
        P.declare_use_sim_time(self, self.default)


def make(cls, context, cli):
    return cls(context=context, cli_args=["--ros-args", *cli])


@pytest.fixture
def wildcard_false(tmp_path):
    path = tmp_path / "wildcard.yaml"
    path.write_text("/**:\n  ros__parameters:\n    use_sim_time: false\n")
    return path


@pytest.mark.parametrize("cls", [TrajectoryNode, WallDefaultNode])
@pytest.mark.parametrize("how", ["default", "-p false", "-p true", "params file /** false"])
def test_use_sim_time(cls, how, context, wildcard_false):
    default = WallDefaultNode.default if cls is WallDefaultNode else True
    cli, expected = {
        "default": ([], default),
        "-p false": (["-p", "use_sim_time:=false"], False),
        "-p true": (["-p", "use_sim_time:=true"], True),
        "params file /** false": (["--params-file", str(wildcard_false)], False),
    }[how]
    node = make(cls, context, cli)
    try:
        assert node.get_parameter("use_sim_time").value is expected
        assert node.get_clock().ros_time_is_active is expected  # the time source followed
        description = node.describe_parameter("use_sim_time").description
        assert "/clock" in description and "default" in description
    finally:
        node.destroy_node()


def test_trajectory_on_wall_time_stamps_the_path_at_once(context):
    node = make(TrajectoryNode, context, ["-p", "use_sim_time:=false"])
    try:
        assert node.start_ns is not None and node.start_ns > 10**18  # wall time (after 2001), not 0.5 s
    finally:
        node.destroy_node()
    node = make(TrajectoryNode, context, [])
    try:
        assert node.start_ns is None  # waits for the simulator's first /clock
    finally:
        node.destroy_node()
