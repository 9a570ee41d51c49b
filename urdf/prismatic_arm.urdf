<?xml version="1.0"?>
<!-- An arm with a prismatic joint: a base turning about z (joint1), a vertical lift
     (`lift`, prismatic along z, 0 to 0.4 m), a shoulder (joint3) and a wrist (joint4)
     about -y. Links are uniform rods along their local x axis (the lift's carriage a
     block); the frame `tool` is at the tip of the last link. Drives:
     prismatic_arm.drives.toml (the lift's in kg, N s/m, N/m). flexjoint, urdf/README.md. -->
<robot name="prismatic_arm">
  <link name="base"/>
  <link name="column">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="3.0"/>
      <inertia ixx="0.04" iyy="0.04" izz="0.004" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></visual>
  </link>
  <link name="carriage">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><box size="0.1 0.1 0.08"/></geometry></visual>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" iyy="0.0113" izz="0.0113" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.3"/></geometry></visual>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0003" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.02" length="0.2"/></geometry></visual>
  </link>
  <link name="tool"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="column"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="80" velocity="3"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="column"/><child link="carriage"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.4" effort="300" velocity="0.5"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="carriage"/><child link="upper"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0" upper="2.0" effort="60" velocity="3"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="upper"/><child link="forearm"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="2.4" effort="30" velocity="3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/><child link="tool"/>
    <origin xyz="0.2 0 0"/>
  </joint>
</robot>
