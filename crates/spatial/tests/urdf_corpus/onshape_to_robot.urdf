<robot name="onshape">
<!-- Link base -->
<link name="base">
<visual>
<origin xyz="0 0 0" rpy="0 -0 0" />
<geometry>
<mesh filename="package://assets/base.stl"/>
</geometry>
<material name="base_material">
<color rgba="0.615686 0.811765 0.929412 1.0"/>
</material>
</visual>
<collision>
<origin xyz="0 0 0" rpy="0 -0 0" />
<geometry>
<mesh filename="package://assets/base.stl"/>
</geometry>
</collision>
<inertial>
<origin xyz="0.001 -0.002 0.03" rpy="0 0 0"/>
<mass value="1.2" />
<inertia ixx="0.0021" ixy="1.0e-5" ixz="-2.0e-6"  iyy="0.0019" iyz="3.0e-6" izz="0.0011" />
</inertial>
</link>

<!-- Frame tip (dummy link + fixed joint) -->
<link name="tip">
<origin xyz="0 0 0" rpy="0 0 0" />
<inertial>
<origin xyz="0 0 0" rpy="0 0 0" />
<mass value="1e-9" />
<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />
</inertial>
</link>

<!-- Link arm -->
<link name="arm">
<inertial>
<origin xyz="0.05 0 0.01" rpy="0.1 0.2 0.3"/>
<mass value="0.3" />
<inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003" />
</inertial>
</link>

<joint name="motor" type="revolute">
<origin xyz="0 0 0.06" rpy="0 -0 1.5707963267948966" />
<parent link="base" />
<child link="arm" />
<axis xyz="0 0 1"/>
<limit effort="10" velocity="8" lower="-2.5" upper="3"/>
<joint_properties friction="0.0"/>
</joint>

<joint name="tip_frame" type="fixed">
<origin xyz="0.1 0 0" rpy="0 -0 0" />
<parent link="arm" />
<child link="tip" />
<axis xyz="0 0 0"/>
</joint>

</robot>
