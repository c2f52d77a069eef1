"""package.xml declares, as rosdep keys, every package the code imports (so `rosdep install
--from-paths src` brings what the nodes need on a Jazzy install), and nothing it does not use.

Imports are read with ast from ddarm_idic/ and launch/ (exec_depend) and test/ (test_depend
or exec_depend).  Python packages map to their rosdep keys (rosdistro's rosdep/python.yaml);
ROS packages are their own keys (jazzy/distribution.yaml).
"""

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# Python module -> rosdep key (None: optional, documented in package.xml instead)
PYTHON_KEYS = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "pinocchio": "pinocchio",
    "rosbags": "python3-rosbags-pip",
    "pytest": "python3-pytest",
    "numba": None,
    "ruckig": None,  # no rosdep key for the Python module: pip (documented in package.xml)
    "dask": None,  # optional: the sweep tool's engine (package.xml says how to install it)
    "distributed": None,
}
ROS_PACKAGES = {"rclpy", "builtin_interfaces", "rcl_interfaces", "rosgraph_msgs", "sensor_msgs",
                "geometry_msgs", "std_msgs", "trajectory_msgs", "nav_msgs", "std_srvs",
                "diagnostic_msgs", "ament_index_python", "lifecycle_msgs", "launch", "launch_ros"}
# not imported, but needed: `ros2 launch` itself, the Panda's URDF (a data package, found through
# the ament index by ddarm_idic.core.robots), colcon for test_colcon_layout
USED_WITHOUT_IMPORT = {"exec_depend": {"ros2launch", "example-robot-data"}, "test_depend": {"python3-colcon-common-extensions"}}
LOCAL = {"ddarm_idic", "bench", "conftest", "rclpy_peer", "core_cases", "fast_arms", "param_fuzz",
         "test_controller_harness", "realtime_runs", "panda_cases"}
LOCAL |= {path.stem for path in (REPO / "test").glob("*.py")}  # the tests' own helper modules


def dependencies(kind):
    root = ET.parse(REPO / "package.xml").getroot()
    return [e.text.strip() for e in root.iter(kind)]


def imported(folder):
    """Top-level modules imported by the .py files under ``folder`` (stdlib and local left out)."""
    modules = set()
    for path in (REPO / folder).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                modules |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                modules.add(node.module.split(".")[0])
    return {m for m in modules if m not in sys.stdlib_module_names and m not in LOCAL}


def key(module):
    if module in PYTHON_KEYS:
        return PYTHON_KEYS[module]
    assert module in ROS_PACKAGES, f"import of '{module}': add its rosdep key to package.xml and this test"
    return module


def test_exec_depends_are_what_the_package_imports():
    needed = {key(m) for m in imported("ddarm_idic") | imported("launch")} - {None}
    exec_depends = dependencies("exec_depend")
    assert len(exec_depends) == len(set(exec_depends)), "a dependency is listed twice"
    assert set(exec_depends) == needed | USED_WITHOUT_IMPORT["exec_depend"]


def test_test_depends_cover_what_only_the_tests_import():
    needed = {key(m) for m in imported("test")} - {None}
    available = set(dependencies("exec_depend")) | set(dependencies("test_depend"))
    assert needed <= available, needed - available
    assert USED_WITHOUT_IMPORT["test_depend"] <= set(dependencies("test_depend"))


def test_package_xml_is_format_3_ament_python_apache():
    root = ET.parse(REPO / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.find("export/build_type").text == "ament_python"
    assert root.find("license").text == "Apache-2.0"
    assert (REPO / "LICENSE").is_file()
    assert "Apache License" in (REPO / "LICENSE").read_text() and "Version 2.0" in (REPO / "LICENSE").read_text()
