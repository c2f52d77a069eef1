"""Tests are filed by what they need (DEVELOPERS.md): ``test/unit`` holds ROS-free tests that
start no node and no console script; a test that takes the ``nodes`` or ``ros_env`` fixture, or
drives a node through ``RosPeer`` / ``FakeArm`` / ``executable``, lives in ``test/nodes`` or
``test/system``."""

import ast

from conftest import REPO

NODE_FIXTURES = {"nodes", "ros_env"}
NODE_HELPERS = {"RosPeer", "FakeArm", "executable"}


def needs_nodes(path) -> list:
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test"):
            found += [f"{node.name}({a.arg})" for a in node.args.args if a.arg in NODE_FIXTURES]
        elif isinstance(node, ast.ImportFrom):
            found += [f"imports {a.name}" for a in node.names if a.name in NODE_HELPERS]
    return found


def test_unit_tests_start_no_nodes():
    files = sorted((REPO / "test" / "unit").glob("test_*.py"))
    assert len(files) > 50
    offenders = {p.name: found for p in files if (found := needs_nodes(p))}
    assert not offenders, offenders


def test_the_check_sees_a_node_test():
    assert needs_nodes(REPO / "test" / "nodes" / "test_controller_timer_mode.py")
