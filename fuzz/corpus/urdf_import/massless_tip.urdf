<robot name="massless">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="ghost"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="10" velocity="3"/></joint>
  <joint name="wrist" type="revolute"><parent link="a"/><child link="ghost"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="3"/></joint>
</robot>
