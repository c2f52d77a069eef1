"""rclpy_internal.parameter_override_names (the one private attribute params.py needs) still reads
the overrides of the installed rclpy: a misspelt ``-p`` name is found, a declared one is not
reported, and a node without the attribute fails loudly."""

import pytest
from rclpy.node import Node

from ddarm_idic.ros import parameters as P
from ddarm_idic.ros.rclpy_internal import InternalApiChanged, parameter_override_names


def test_overrides_from_the_command_line_are_read(context, tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("probe:\n  ros__parameters:\n    from_file: 2.0\n")
    node = Node("probe", context=context,
                cli_args=["--ros-args", "-p", "radius:=0.3", "-p", "raduis:=0.3", "--params-file", str(params)])
    try:
        assert {"radius", "raduis", "from_file"} <= set(parameter_override_names(node))
        node.declare_parameter("radius", 0.25)
        assert P.unknown_overrides(node) == ["from_file", "raduis"]
    finally:
        node.destroy_node()


def test_a_changed_rclpy_fails_loudly():
    class NoOverrides:
        pass

    with pytest.raises(InternalApiChanged, match="_parameter_overrides"):
        parameter_override_names(NoOverrides())
