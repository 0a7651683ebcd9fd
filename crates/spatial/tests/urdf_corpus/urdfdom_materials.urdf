<?xml version="1.0" encoding="utf-8"?>
<!-- The shape urdfdom's exporter writes: materials at the top level and inside visuals, each
     with an empty <texture/> and a <color>. -->
<robot name="pan_tilt">
  <material name="grey">
    <texture />
    <color rgba="0.5 0.5 0.5 1" />
  </material>
  <material name="blue"><texture/><color rgba="0 0 0.8 1"/></material>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <mass value="2.5" />
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.015" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <geometry><cylinder radius="0.1" length="0.1" /></geometry>
      <material name="grey"><texture /><color rgba="0.5 0.5 0.5 1" /></material>
    </visual>
  </link>
  <link name="pan">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0" />
      <mass value="0.8" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001" />
    </inertial>
    <visual>
      <geometry><box size="0.05 0.05 0.04" /></geometry>
      <material name="blue" />
    </visual>
  </link>
  <link name="tilt">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0" />
      <mass value="0.4" />
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008" />
    </inertial>
  </link>
  <joint name="pan_joint" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0" />
    <parent link="base" />
    <child link="pan" />
    <axis xyz="0 0 1" />
    <limit lower="-2.5" upper="2.5" effort="5" velocity="3" />
  </joint>
  <joint name="tilt_joint" type="revolute">
    <origin xyz="0 0 0.04" rpy="0 0 0" />
    <parent link="pan" />
    <child link="tilt" />
    <axis xyz="0 1 0" />
    <limit lower="-1.2" upper="0.6" effort="2" velocity="3" />
  </joint>
</robot>
