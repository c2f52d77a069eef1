"""ament_python package set-up: `colcon build` on a Jazzy install, `pip install -e .` in a venv."""

from glob import glob

from setuptools import find_packages, setup

package_name = "ddarm_idic"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*", "bench", "bench.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*")),
        ("share/" + package_name + "/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="ddarm_idic maintainers",
    maintainer_email="maintainers@ddarm-idic.invalid",
    description="Inertially decoupled impedance control of redundant arms (ROS 2 Jazzy)",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "simulator = ddarm_idic.nodes.simulator:main",
            "idic_controller = ddarm_idic.nodes.idic_controller:main",
            "trajectory = ddarm_idic.nodes.trajectory:main",
            "recorder = ddarm_idic.nodes.recorder:main",
            "bringup = ddarm_idic.cli.bringup:main",
            "analyze = ddarm_idic.cli.analyze:main",
            "scenario = ddarm_idic.cli.scenario:main",
            "compare = ddarm_idic.cli.compare:main",
            "sweep = ddarm_idic.cli.sweep:main",
            "fake_arm_driver = ddarm_idic.nodes.fake_arm_driver:main",
        ],
    },
)
