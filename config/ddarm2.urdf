<?xml version="1.0"?>
<!--
  Planar 3-link model standing in for POSTECH DDArm-II (paper section 5).
  The paper gives no numbers; these are the project's assumptions (see README):
  link lengths 0.40 / 0.30 / 0.20 m, masses 12.0 / 7.5 / 3.0 kg (a direct-drive
  arm carries its motors), centre of mass mid-link, slender-rod inertias
  (izz = iyy = m L^2 / 12), effort limits 200 / 100 / 40 N m.
  All joints turn about z; the arm moves in the horizontal x-y plane, so gravity
  (along -z) does no work in the plane.
-->
<robot name="ddarm2">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="200.0" velocity="10.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.20 0 0" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.16"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.40 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100.0" velocity="10.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="7.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.05625" iyz="0" izz="0.05625"/>
    </inertial>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="40.0" velocity="10.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.10 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>

  <joint name="ee_fixed" type="fixed">
    <parent link="link3"/>
    <child link="ee_link"/>
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>
