"""Launch the ddarm_idic nodes on a ROS 2 Jazzy install, with the rules of `bringup`.

    ros2 launch ddarm_idic ddarm_idic.launch.py                    # lockstep, until Ctrl-C
    ros2 launch ddarm_idic ddarm_idic.launch.py duration:=6.6      # the paper scenario, then exit
    ros2 launch ddarm_idic ddarm_idic.launch.py mode:=realtime     # wall-clock sim and controller
    ros2 launch ddarm_idic ddarm_idic.launch.py record:=/tmp/bag   # also record a bag

Arguments: ``params_file`` (default: the installed config/ddarm_idic.yaml), ``mode``
(lockstep | realtime; the controller runs in the same mode), ``duration``
(s of sim time, 0 = forever), ``record`` (bag path; empty = no recording), ``record_over_dds``
(false: the simulator records in its own process, its ``record`` parameter, as ``bringup
--record``; true: a ``recorder`` process records every topic over DDS, ``--record-over-dds``).

Same start order, gating and shutdown as ``bringup`` (ddarm_idic/cli/bringup.py):

* start order (each node once the previous one's process has started, OnProcessStart):
  lockstep: [recorder], trajectory, simulator, controller, their start-ups overlapping (the
  paused simulator sits at t = 0, so the path starts at start_delay, and the controller,
  ``wait_for_reference``, does not tick before it has the path: its first tick is the t = 0
  state with the path whatever the order of start-up and discovery); realtime: [recorder],
  trajectory, controller, then the simulator once the controller's lifecycle state is
  ``active`` (a real-time simulator waits for nobody).  That wait is done by ``launch_gate``
  (a short process asking ``/idic_controller/get_state``, ddarm_idic/cli/launch_gate.py); the
  simulator starts when it exits 0.  The controller is a managed node that configures and
  activates itself (``autostart``, its default); with ``autostart: false`` in the params
  file, drive it with ``ros2 lifecycle set /idic_controller configure`` and ``activate``
  (docs/nodes.md "Lifecycle") and the gate waits for that.  With ``record`` and
  ``record_over_dds``, the simulator publishes nothing before the recorder is matched on the
  25 kHz topics it records
  (``wait_for_subscribers``): the bag has every step from t = 0.
* discovery: every process gets bringup's Fast DDS discovery profile
  (config/fastdds_discovery.xml, as FASTRTPS_DEFAULT_PROFILES_FILE) unless another RMW or a
  profile of the user's is set (ddarm_idic/ros/discovery_profile.py).
* shutdown when any node exits (OnProcessExit): the simulator ending with code 0 (its
  ``duration`` reached) shuts down after LAST_MESSAGES_S (the controller's last messages);
  any other exit (a controller exiting with code 2, a crash) shuts down at once.
* signals: SIGINT first; SIGTERM after SIGINT_TIMEOUT_S (the process writing the bag, recorder or
  recording simulator: RECORDER_SIGINT_TIMEOUT_S, room for its final drain and closing the bag),
  SIGKILL after SIGTERM_TIMEOUT_S more.

Topic remaps: add ``(from, to)`` pairs to REMAPPINGS; they apply to the node (the gate asks
the controller node itself, which no topic remap moves).
"""

import os
import sys

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    ExecuteProcess,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    TimerAction,
)
from launch.event_handlers import OnProcessExit, OnProcessStart
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = "ddarm_idic"

#: Remap rules per node name, e.g. "idic_controller": [("/joint_states", "/arm/joint_states")].
#: The controller's inputs are the simulator's control-rate copies of the tick state and wrench
#: (bringup's CONTROLLER_REMAPPINGS): it acts on one state in 100 of the 25 kHz topics.
REMAPPINGS = {
    "recorder": [],
    "trajectory": [],
    "simulator": [],
    "idic_controller": [
        ("/joint_states", "/simulator/driver_rate/joint_states"),
        ("/ft_sensor/wrench", "/simulator/driver_rate/wrench"),
    ],
}

# bringup's defaults (--sigint-timeout 3, the recorder 4x, --sigterm-timeout 1.5,
# --match-timeout 30)
SIGINT_TIMEOUT_S = 3.0
RECORDER_SIGINT_TIMEOUT_S = 4 * SIGINT_TIMEOUT_S
SIGTERM_TIMEOUT_S = 1.5
MATCH_TIMEOUT_S = 30.0
LAST_MESSAGES_S = 0.3

#: What the gate of each mode waits for and the node it watches (bringup's wait_for_controller:
#: the controller's lifecycle state active); lockstep needs none.
GATES = {
    "realtime": ("active", "idic_controller"),
}


def discovery_environment():
    """bringup's Fast DDS discovery profile (ddarm_idic/ros/discovery_profile.py) for the nodes,
    unless the user chose a profile or another RMW: {variable: file} or {}."""
    from ddarm_idic.ros.discovery_profile import PROFILE_VARIABLE, discovery_profile

    path = os.path.join(get_package_share_directory(PACKAGE), "config", "fastdds_discovery.xml")
    profile = discovery_profile(os.environ, path)
    return {PROFILE_VARIABLE: profile} if profile else {}


def recording_gate(params_file, record):
    """The simulator's wait_for_subscribers with a recorder (ddarm_idic/cli/recording_gate.py)."""
    from ddarm_idic.cli.recording_gate import recorded_state_topics

    topics = recorded_state_topics(params_file) if record else []
    return {"wait_for_subscribers": topics} if topics else {}


def in_process_recording(params_file, record):
    """The simulator's record parameters (ddarm_idic/cli/recording_gate.py, bringup --record)."""
    from ddarm_idic.cli.recording_gate import in_process

    return in_process(params_file, record) if record else {}


def ros_node(name, parameters, writes_bag=False):
    """A Node action of this package: executable = node name, its remaps and stop timeouts."""
    writes_bag = writes_bag or name == "recorder"
    sigint_timeout = RECORDER_SIGINT_TIMEOUT_S if writes_bag else SIGINT_TIMEOUT_S
    return Node(
        additional_env=discovery_environment(),
        package=PACKAGE,
        executable=name,
        name=name,
        output="screen",
        parameters=parameters,
        remappings=REMAPPINGS[name],
        sigterm_timeout=str(sigint_timeout),  # launch: s after SIGINT before SIGTERM
        sigkill_timeout=str(SIGTERM_TIMEOUT_S),  # launch: s after SIGTERM before SIGKILL
    )


def gate_process(mode):
    condition, watched_node = GATES[mode]
    return ExecuteProcess(
        cmd=[sys.executable, "-m", "ddarm_idic.cli.launch_gate", condition,
             "--node", f"/{watched_node}", "--timeout", str(MATCH_TIMEOUT_S)],
        name="launch_gate",
        additional_env=discovery_environment(),
        output="screen",
        sigterm_timeout=str(SIGINT_TIMEOUT_S),
        sigkill_timeout=str(SIGTERM_TIMEOUT_S),
    )


def start_after_gate(node):
    """OnProcessExit callback of the gate: start ``node`` when the gate exited 0."""

    def on_exit(event, context):
        if context.is_shutdown:
            return None
        if event.returncode == 0:
            return [node]
        reason = f"launch_gate exited with code {event.returncode}"
        return [EmitEvent(event=Shutdown(reason=reason))]

    return on_exit


def shutdown_on_exit(name):
    """OnProcessExit callback of a node: every exit ends the launch (bringup's rule)."""

    def on_exit(event, context):
        if context.is_shutdown:
            return None
        if name == "simulator" and event.returncode == 0:
            return [
                LogInfo(msg="simulator finished; stopping the other nodes"),
                TimerAction(period=LAST_MESSAGES_S,
                            actions=[EmitEvent(event=Shutdown(reason="simulator finished"))]),
            ]
        return [EmitEvent(event=Shutdown(reason=f"{name} exited with code {event.returncode}"))]

    return on_exit


def launch_setup(context):
    """The actions for the evaluated arguments (mode decides the order)."""
    params_file = LaunchConfiguration("params_file").perform(context)
    mode = LaunchConfiguration("mode").perform(context)
    duration = float(LaunchConfiguration("duration").perform(context))
    record = LaunchConfiguration("record").perform(context)
    over_dds = bool(record) and LaunchConfiguration("record_over_dds").perform(context) == "true"
    lockstep = mode == "lockstep"

    nodes = {
        "trajectory": ros_node("trajectory", [params_file]),
        # with a recorder: no step before it is matched on the 25 kHz topics it records (bringup's
        # rule); without one the simulator records the bag itself (bringup --record)
        "simulator": ros_node("simulator", [params_file, {
            "mode": mode, "duration": duration,
            **(recording_gate(params_file, record) if over_dds
               else in_process_recording(params_file, record))}],
            writes_bag=bool(record) and not over_dds),
        # lockstep: no tick before the reference, whatever the discovery order (bringup's rule)
        "idic_controller": ros_node(
            "idic_controller",
            [params_file, {"mode": "lockstep", "wait_for_reference": True} if lockstep
             else {"mode": "realtime"}]),
    }
    if over_dds:
        nodes["recorder"] = ros_node("recorder", [params_file, {"output": record}])

    # bringup's order: lockstep all together (the controller's wait_for_reference), the
    # real-time simulator once the controller is up (realtime)
    if lockstep:
        order, gate = ("recorder", "trajectory", "simulator", "idic_controller"), None
    else:
        order, gate = ("recorder", "trajectory", "idic_controller"), gate_process(mode)
    chain = [nodes[name] for name in order if name in nodes] + ([gate] if gate else [])

    actions = []  # the handlers first, then the first process (its start event finds them)
    for previous, following in zip(chain, chain[1:]):
        actions.append(RegisterEventHandler(
            OnProcessStart(target_action=previous, on_start=[following])))
    if gate is not None:
        actions.append(RegisterEventHandler(OnProcessExit(target_action=gate,
                                                          on_exit=start_after_gate(nodes["simulator"]))))
    for name, node in nodes.items():
        actions.append(RegisterEventHandler(
            OnProcessExit(target_action=node, on_exit=shutdown_on_exit(name))))
    actions.append(chain[0])
    return actions


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory(PACKAGE), "config", "ddarm_idic.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=default_params,
                              description="parameter file for every node"),
        DeclareLaunchArgument("mode", default_value="lockstep",
                              description="lockstep | realtime", choices=["lockstep", "realtime"]),
        DeclareLaunchArgument("duration", default_value="0.0",
                              description="s of sim time before the simulator exits; "
                                          "0 runs forever"),
        DeclareLaunchArgument("record", default_value="",
                              description="bag path; empty: no recording"),
        DeclareLaunchArgument("record_over_dds", default_value="false",
                              description="false: the simulator records in its own process; "
                                          "true: a recorder process, every topic over DDS",
                              choices=["false", "true"]),
        OpaqueFunction(function=launch_setup),
    ])
