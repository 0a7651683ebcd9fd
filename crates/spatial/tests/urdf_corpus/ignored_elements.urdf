<?xml version="1.0"?>
<!-- Everything here but the inertials and joints is for other tools: visuals whose geometry
     is incomplete, sensors, unknown elements and attributes, CDATA, a comment with -- in it. -->
<robot name="sensor_head" xmlns:gz="http://gazebosim.org/schema">
  <link name="base" custom="yes">
    <inertial><mass value="3"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
    <visual><geometry><mesh/></geometry></visual>
    <visual><geometry><box/></geometry><material name="m"><texture/></material></visual>
    <collision><geometry><cylinder/></geometry></collision>
    <collision><geometry><sphere radius="not-a-number"/></geometry></collision>
    <unknown_element with="attributes"><nested/></unknown_element>
  </link>
  <link name="neck">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <link name="camera">
    <inertial><mass value="0.1"/><inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
    <sensor name="cam" update_rate="30"><camera><image width="640" height="480"/></camera></sensor>
  </link>
  <joint name="neck_yaw" type="revolute" unknown_attribute="1">
    <origin xyz="0 0 0.2"/>
    <parent link="base"/>
    <child link="neck"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="2" velocity="2"/>
    <mimic joint="none-really" multiplier="x"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <origin xyz="0.05 0 0.1" rpy="0 0.5 0"/>
    <parent link="neck"/>
    <child link="camera"/>
  </joint>
  <sensor name="imu" type="imu"><parent link="base"/><origin xyz="0 0 0"/></sensor>
  <gazebo reference="camera">
    <sensor type="camera" name="cam"><plugin name="p" filename="libp.so"><![CDATA[ <not> & parsed ]]></plugin></sensor>
    <gz:extra value="&unknown;"/>
  </gazebo>
</robot>
