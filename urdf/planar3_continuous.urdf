<?xml version="1.0"?>
<!-- A 3-link planar arm moving in the x-z plane (joint axes along -y, a positive angle lifts
     the arm). joint1 is `continuous` (the base may turn any number of times); joint2 and
     joint3 are revolute with limits. Links are uniform rods along their local x axis; the
     frame `tool` is at the tip of link 3. Drives: planar3_continuous.drives.toml.
     flexjoint, urdf/README.md. -->
<robot name="planar3_continuous">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" iyy="0.016" izz="0.016" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.3"/></geometry></visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.125 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" iyy="0.0083" izz="0.0083" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.125 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.25"/></geometry></visual>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.075 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.075 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.02" length="0.15"/></geometry></visual>
  </link>
  <link name="tool"/>
  <joint name="joint1" type="continuous">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 -1 0"/>
    <limit effort="100" velocity="5"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="60" velocity="5"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="30" velocity="5"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/><child link="tool"/>
    <origin xyz="0.15 0 0"/>
  </joint>
</robot>
