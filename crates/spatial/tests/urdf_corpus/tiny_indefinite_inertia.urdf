<?xml version="1.0"?>
<!-- A mobile manipulator's sensor link whose CAD-computed inertia is not positive
     semi-definite: principal moments 9.1e-8, -3.5e-8, 3.5e-8 kg m^2. -->
<robot name="base_with_sensor">
  <link name="base_link">
    <inertial><mass value="20"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.8"/></inertial>
  </link>
  <link name="mast">
    <inertial><origin xyz="0 0 0.3"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="sensor_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0" ixy="3.5e-8" ixz="0" iyy="0" iyz="0" izz="9.1e-8"/>
    </inertial>
  </link>
  <joint name="mast_joint" type="prismatic">
    <origin xyz="0 0 0.4"/>
    <parent link="base_link"/>
    <child link="mast"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="300" velocity="0.1"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <origin xyz="0.1 0 0.6"/>
    <parent link="mast"/>
    <child link="sensor_link"/>
  </joint>
</robot>
