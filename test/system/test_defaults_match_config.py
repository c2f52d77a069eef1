"""config/ddarm_idic.yaml says "every value here is also the node's declared default": each node,
started with no parameter file, has exactly the YAML's parameters with the YAML's values and
types (a 6 where the node declares 6.0 would be a different parameter to ROS)."""

import yaml
from conftest import CONFIG, wait_until
from rcl_interfaces.srv import ListParameters
from rclpy_peer import RosPeer

NODES = ("simulator", "idic_controller", "trajectory", "recorder")
# declared by rclpy itself in every node, not by ddarm_idic
RCLPY_OWN = {"start_type_description_service"}


def declared_parameters(peer, node_name):
    response = wait_until(
        lambda: peer.call(ListParameters, f"/{node_name}/list_parameters", ListParameters.Request(), timeout=5.0),
        timeout=90.0, interval=0.5,
    )
    assert response is not None, f"/{node_name}/list_parameters did not answer"
    names = sorted(set(response.result.names) - RCLPY_OWN)
    return dict(zip(names, peer.get_parameters(node_name, names)))


def typed(value):
    """A value with its ROS type made visible (bool, int, float, str; lists element-wise)."""
    if isinstance(value, (list, tuple)):
        return [typed(v) for v in value]
    return (type(value).__name__, value)


def test_every_node_default_is_the_config_value(nodes, ros_env, tmp_path):
    config = yaml.safe_load(CONFIG.read_text())
    assert set(config) == set(NODES)
    for name in NODES:
        # cwd: the recorder's default output is a new bag folder in the working directory
        nodes.start(name, params_file=None, cwd=tmp_path)
    with RosPeer(ros_env) as peer:
        for name in NODES:
            declared = declared_parameters(peer, name)
            expected = config[name]["ros__parameters"]
            assert sorted(declared) == sorted(expected), name
            for key, value in expected.items():
                assert typed(declared[key]) == typed(value), f"{name}.{key}: node {declared[key]!r}, YAML {value!r}"
