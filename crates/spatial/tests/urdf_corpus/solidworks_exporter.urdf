<?xml version="1.0" encoding="utf-8"?>
<!-- This URDF imitates the SolidWorks to URDF exporter's output: every joint gets a <limit>
     with zeros, empty material names, upper-case mesh extensions. -->
<robot
  name="sw_arm">
  <link
    name="base_link">
    <inertial>
      <origin
        xyz="-0.0012 0.0003 0.0421"
        rpy="0 0 0" />
      <mass
        value="3.2" />
      <inertia
        ixx="0.0102"
        ixy="-1.2E-05"
        ixz="2.1E-05"
        iyy="0.0098"
        iyz="-4.0E-06"
        izz="0.0071" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm/meshes/base_link.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
  </link>
  <link
    name="link1">
    <inertial>
      <origin
        xyz="0 0.0102 0.083"
        rpy="0 0 0" />
      <mass
        value="1.1" />
      <inertia
        ixx="0.0031"
        ixy="0"
        ixz="0"
        iyy="0.0030"
        iyz="1.5E-04"
        izz="0.0008" />
    </inertial>
  </link>
  <joint
    name="joint1"
    type="revolute">
    <origin
      xyz="0 0 0.1"
      rpy="0 0 0" />
    <parent
      link="base_link" />
    <child
      link="link1" />
    <axis
      xyz="0 0 1" />
    <limit
      lower="0"
      upper="0"
      effort="0"
      velocity="0" />
    <calibration rising="0.0" />
    <dynamics damping="0.7" friction="0.1" />
    <safety_controller soft_lower_limit="-1.5" soft_upper_limit="1.5" k_position="100" k_velocity="10" />
  </joint>
  <link
    name="link2">
    <inertial>
      <origin
        xyz="0.1 0 0"
        rpy="0 0 0" />
      <mass
        value="0.6" />
      <inertia
        ixx="0.0002"
        ixy="0"
        ixz="0"
        iyy="0.0021"
        iyz="0"
        izz="0.0021" />
    </inertial>
  </link>
  <joint
    name="joint2"
    type="prismatic">
    <origin
      xyz="0 0 0.17"
      rpy="1.5708 0 0" />
    <parent
      link="link1" />
    <child
      link="link2" />
    <axis
      xyz="1 0 0" />
    <limit
      lower="-0.05"
      upper="0.2"
      effort="40"
      velocity="0.5" />
  </joint>
</robot>
