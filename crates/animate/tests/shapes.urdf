<?xml version="1.0"?>
<!-- A two-joint arm drawn with URDF visual primitives, for the animate tests: the base is a
     cylinder, the arm a box and a rotated cylinder with a sphere welded at its end (a fixed
     joint: a frame of the model, drawn on the arm), the tool a mesh only (not read: it keeps the
     capsule drawing). -->
<robot name="shapes">
  <material name="blue"><color rgba="0.1 0.2 0.9 1"/></material>
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.01" izz="0.01"/></inertial>
    <visual>
      <origin xyz="0.2 0 0"/>
      <geometry><box size="0.4 0.06 0.06"/></geometry>
      <material name="red"><color rgba="0.9 0.1 0.1 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="hand">
    <visual><geometry><sphere radius="0.05"/></geometry><material name="blue"/></visual>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.2"/><inertia ixx="0.0005" iyy="0.0005" izz="0.0001"/></inertial>
    <visual><geometry><mesh filename="package://shapes/tool.stl"/></geometry></visual>
  </link>
  <joint name="pan" type="revolute">
    <origin xyz="0 0 0.15"/>
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/>
  </joint>
  <joint name="hand_weld" type="fixed">
    <origin xyz="0.4 0 0"/>
    <parent link="arm"/><child link="hand"/>
  </joint>
  <joint name="wrist" type="revolute">
    <origin xyz="0.4 0 0"/>
    <parent link="arm"/><child link="tool"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="2" velocity="3"/>
  </joint>
</robot>
