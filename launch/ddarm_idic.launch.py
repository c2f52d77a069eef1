"""Launch the ddarm_idic nodes on a ROS 2 Jazzy install (what `bringup` does in the venv).

    ros2 launch ddarm_idic ddarm_idic.launch.py                       # lockstep, runs until Ctrl-C
    ros2 launch ddarm_idic ddarm_idic.launch.py duration:=6.6         # the paper scenario, then exit
    ros2 launch ddarm_idic ddarm_idic.launch.py mode:=realtime        # wall-clock simulator, timer controller
    ros2 launch ddarm_idic ddarm_idic.launch.py record:=/tmp/idic_bag # also record a bag

Arguments: ``params_file`` (default: the installed config/ddarm_idic.yaml), ``mode``
(lockstep | realtime; the controller runs lockstep or timer accordingly), ``duration``
(s of sim time, 0 = forever; the launch shuts down when the simulator exits), ``record``
(bag path; empty = no recorder).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

PACKAGE = "ddarm_idic"


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory(PACKAGE), "config", "ddarm_idic.yaml")
    params_file = LaunchConfiguration("params_file")
    mode = LaunchConfiguration("mode")
    duration = LaunchConfiguration("duration")
    record = LaunchConfiguration("record")
    controller_mode = PythonExpression(["'timer' if '", mode, "' == 'realtime' else 'lockstep'"])

    simulator = Node(
        package=PACKAGE,
        executable="simulator",
        name="simulator",
        output="screen",
        parameters=[params_file, {"mode": mode, "duration": duration}],
    )
    controller = Node(
        package=PACKAGE,
        executable="idic_controller",
        name="idic_controller",
        output="screen",
        parameters=[params_file, {"mode": controller_mode}],
    )
    trajectory = Node(
        package=PACKAGE,
        executable="trajectory",
        name="trajectory",
        output="screen",
        parameters=[params_file],
    )
    recorder = Node(
        package=PACKAGE,
        executable="recorder",
        name="recorder",
        output="screen",
        parameters=[params_file, {"output": record}],
        condition=IfCondition(PythonExpression(["'", record, "' != ''"])),
    )
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=default_params,
                              description="parameter file for every node"),
        DeclareLaunchArgument("mode", default_value="lockstep",
                              description="lockstep | realtime", choices=["lockstep", "realtime"]),
        DeclareLaunchArgument("duration", default_value="0.0",
                              description="s of sim time before the simulator exits; 0 runs forever"),
        DeclareLaunchArgument("record", default_value="",
                              description="bag path for the recorder; empty: no recording"),
        recorder,
        trajectory,
        controller,
        simulator,
        # when the simulator ends (duration reached or a failure), stop everything
        RegisterEventHandler(OnProcessExit(target_action=simulator, on_exit=[EmitEvent(event=Shutdown(
            reason="simulator exited"))])),
    ])
