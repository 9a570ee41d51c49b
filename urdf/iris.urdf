<?xml version="1.0"?>
<!--
  IRIS two-link arm of the paper's Section 4 (Lin & Goldenberg), as fixed by
  flexjoint's docs/iris.md. World z up, the arm moves in the x-z plane.
  Joint axes are -y so that a positive angle lifts the arm: q1 is measured from
  the horizontal x axis, q2 is the elbow angle relative to link 1.
  Lumped parameters reproduced: a1=0.1499 a2=0.0311 a3=0.0235 a4=0.6762 a5=0.1288.
  Drive parameters (no URDF field for them) are in iris.drives.toml beside this file.
  See README.md in this folder for every chosen value and its provenance.
-->
<robot name="iris">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.85 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="tool_red"><color rgba="0.85 0.15 0.15 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="50" velocity="10"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="4.937465838509317"/>
      <inertia ixx="0.0036136092550441722" ixy="0" ixz="0" iyy="0.03613609255044172" iyz="0" izz="0.03613609255044172"/>
    </inertial>
    <visual>
      <origin xyz="0.09122670807453416 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.18245341614906832"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.18245341614906832 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="50" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.1288 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001451056" ixy="0" ixz="0" iyy="0.014510559999999999" iyz="0" izz="0.014510559999999999"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>
</robot>
