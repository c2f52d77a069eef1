<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ddarm_idic</name>
  <version>0.1.0</version>
  <description>
    Inertially decoupled impedance control (IDIC) of kinematically redundant arms:
    weighted joint-space decomposition with Pinocchio, a 25 kHz simulator of a 3-link
    planar arm against a stiff wall, the IDIC controller at 250 Hz, the paper's circle
    trajectory, bag recording with rosbags and Fig. 3-style analysis.
  </description>
  <maintainer email="maintainers@ddarm-idic.invalid">ddarm_idic maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Keys as rosdep resolves them on Jazzy: ROS packages of jazzy/distribution.yaml,
       python3-* keys of rosdep/python.yaml (rosdistro). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- the Franka Panda of the named arm `panda` (config/panda.yaml): its URDF, found through
       the ament index (the Pinocchio team's robot set, released for Jazzy) -->
  <exec_depend>example-robot-data</exec_depend>
  <!-- rosbags is not packaged for Debian/Ubuntu; this key installs it with pip -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- ruckig (the online trajectory generator of the streamed targets and the path of poses)
       has no rosdep key for its Python module (the ROS package ruckig is the C++ library
       only): pip install ruckig==0.19.4 (requirements.txt) -->
  <!-- numba is optional (rosdep key python3-numba): it compiles the controller tick (about
       25 us per tick; without it numpy, about 150 us, well inside the 4 ms period). Tested
       with numba 0.68.1 from PyPI, not with the distribution's: pip install numba==0.68.1 -->
  <!-- dask[distributed] is optional, no rosdep key declared: only the `sweep` tool runs on it
       (docs/tuning.md). Tested with 2026.11.0 from PyPI: pip install "dask[distributed]==2026.11.0" -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
