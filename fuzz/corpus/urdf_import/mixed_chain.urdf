<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"><inertial><mass value="5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.1 0 0" rpy="0.3 0.2 0.1"/><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial></link>
  <link name="bracket"><inertial><mass value="0.2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="wheel"><inertial><mass value="0.3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="rail" type="prismatic"><parent link="base"/><child link="slider"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
  <joint name="weld" type="fixed"><parent link="slider"/><child link="bracket"/>
    <origin xyz="0 0.1 0" rpy="1.5707963267948966 0 0"/></joint>
  <joint name="spin" type="continuous"><parent link="bracket"/><child link="wheel"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0.6 0.8"/></joint>
  <joint name="tip" type="fixed"><parent link="wheel"/><child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/></joint>
</robot>
