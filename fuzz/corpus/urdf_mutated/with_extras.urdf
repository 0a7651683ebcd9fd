<?xml version="1.0"?>
<robot name="extras">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry><material name="blue"/></visual>
    <collision><geometry><cylinder radius="0.1" length="0.5"/></geometry></collision></link>
  <link name="arm"><inertial><origin xyz="0 0 0.25"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://x/arm.dae" scale="1 1 1"/></geometry></visual></link>
  <joint name="elbow" type="revolute"><parent link="base"/><child link="arm"/><origin rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0 1"/><limit effort="3" velocity="2"/><dynamics damping="0.1" friction="0"/>
    <safety_controller soft_lower_limit="-1" soft_upper_limit="1" k_velocity="1"/></joint>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow"><hardwareInterface>EffortJointInterface</hardwareInterface></joint></transmission>
  <gazebo reference="arm"><material>Gazebo/Blue</material></gazebo>
</robot>
