<?xml version="1.0"?>
<?xml-model href="urdf.xsd"?>
<!DOCTYPE robot>
<!-- A URDF prepared for MuJoCo's importer: a <mujoco> block of compiler options, point masses
     (an <inertial> without <inertia>) and inertias that leave out their zero products. -->
<robot name="pendulum2">
  <mujoco>
    <compiler meshdir="../meshes/" balanceinertia="true" discardvisual="false" fusestatic="false"/>
  </mujoco>
  <link name="world"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.5"/>
      <mass value="1"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0 0 -0.25"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" iyy="0.004" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="world"/>
    <child link="upper"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="elbow" type="continuous">
    <origin xyz="0 0 -1"/>
    <parent link="upper"/>
    <child link="lower"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
