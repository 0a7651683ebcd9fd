<?xml version="1.0"?>
<!-- GENERATED FILE - do not edit. Regenerate with: python3 models/generate_hoap3.py
     Fujitsu HOAP-3 humanoid for rigidtree: 26 revolute joints, root link WAIST (pelvis).
     Sources, per number: models/README.md and the tables in models/generate_hoap3.py.
       S1 Fujitsu HOAP-3 MassProperty.xls (mass, CoM, inertia about CoM in link axes)
       S3 jrl-umi3218/hoap3_description@1d45fb2 hoap3.urdf (names, tree, origins, axes, limits)
       S6/S7 UC3M hoap3_movement_simulation (torque limits)
     WAIST frame: +y up, +x forward, -z robot left (S3 base_link->WAIST is rpy pi/2 0 0).
     R_FOOT/L_FOOT: sole centres, z up and x forward at q = 0 (S3's sole frames are rotated).
     No visual or collision geometry. -->
<robot name="hoap3">

  <!-- ===== links (depth-first from WAIST) ===== -->
  <link name="WAIST">
    <!-- S1 BODY_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0322707 0.0111375 -0.000329172" rpy="0.0 0.0 0.0"/>
      <mass value="0.417"/>
      <inertia ixx="0.000660777" ixy="6.74647e-06" ixz="4.93444e-06" iyy="0.000642117" iyz="-1.51777e-06" izz="0.000170178"/>
    </inertial>
  </link>
  <link name="CHEST">
    <!-- S1 BODY_JOINT[1] (3.26 kg: CPU, LAN, battery on), mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.049489 0.000892912 0.0841741" rpy="0.0 0.0 0.0"/>
      <mass value="3.26"/>
      <inertia ixx="0.0121947" ixy="0.000295479" ixz="0.000684001" iyy="0.0175644" iyz="0.000145795" izz="0.0156708"/>
    </inertial>
  </link>
  <link name="H_PAN">
    <!-- S1 HEAD_JOINT[1], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.00539731 -0.00158067 0.0564034" rpy="0.0 0.0 0.0"/>
      <mass value="0.071"/>
      <inertia ixx="6.90569e-05" ixy="1.08546e-06" ixz="-9.83691e-06" iyy="6.41244e-05" iyz="5.08942e-06" izz="3.33541e-05"/>
    </inertial>
  </link>
  <link name="H_TILT"/>
  <link name="H_ROLL">
    <!-- S1 HEAD_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00103952 -0.00517985 1.82267e-05" rpy="0.0 0.0 0.0"/>
      <mass value="0.412"/>
      <inertia ixx="0.000552356" ixy="7.77318e-06" ixz="3.17868e-06" iyy="0.00073214" iyz="4.57784e-07" izz="0.000682132"/>
    </inertial>
  </link>
  <link name="HEAD"/>
  <link name="EYE"/>
  <link name="R_SFE">
    <!-- S1 RARM_JOINT[1], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="8.28367e-05 0.00666808 0.00634824" rpy="0.0 0.0 0.0"/>
      <mass value="0.21"/>
      <inertia ixx="8.66688e-05" ixy="6.58521e-08" ixz="-5.21141e-07" iyy="6.69963e-05" iyz="3.24962e-06" izz="7.29623e-05"/>
    </inertial>
  </link>
  <link name="R_SAA">
    <!-- S1 RARM_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00065756 -0.0463848 -0.00377395" rpy="0.0 0.0 0.0"/>
      <mass value="0.234"/>
      <inertia ixx="0.000190208" ixy="4.38002e-06" ixz="-1.91098e-07" iyy="9.55647e-05" iyz="1.0948e-05" izz="0.000166913"/>
    </inertial>
  </link>
  <link name="R_SHR">
    <!-- S1 RARM_JOINT[3], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00272189 -0.00160245 -0.00220452" rpy="0.0 0.0 0.0"/>
      <mass value="0.1965"/>
      <inertia ixx="6.49972e-05" ixy="-1.21159e-07" ixz="1.21288e-06" iyy="5.29142e-05" iyz="6.02001e-07" izz="6.80659e-05"/>
    </inertial>
  </link>
  <link name="R_EB">
    <!-- S1 RARM_JOINT[4], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.00100237 0.0664225 -0.000615512" rpy="0.0 0.0 0.0"/>
      <mass value="0.216"/>
      <inertia ixx="0.000360567" ixy="-4.53239e-07" ixz="8.95113e-07" iyy="0.000103381" iyz="2.20497e-05" izz="0.000336596"/>
    </inertial>
  </link>
  <link name="R_WR">
    <!-- A4 placeholder (no S1 entry; keeps the mass matrix regular) -->
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-09" ixy="0.0" ixz="0.0" iyy="1e-09" iyz="0.0" izz="1e-09"/>
    </inertial>
  </link>
  <link name="R_HAND"/>
  <link name="L_SFE">
    <!-- S1 LARM_JOINT[1], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-3.64197e-05 0.00664174 -0.00634825" rpy="0.0 0.0 0.0"/>
      <mass value="0.21"/>
      <inertia ixx="8.6676e-05" ixy="8.54331e-08" ixz="2.13651e-07" iyy="6.69975e-05" iyz="-3.1487e-06" izz="7.29706e-05"/>
    </inertial>
  </link>
  <link name="L_SAA">
    <!-- S1 LARM_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.000747218 -0.0463619 -0.00377403" rpy="0.0 0.0 0.0"/>
      <mass value="0.234"/>
      <inertia ixx="0.000190701" ixy="-4.53865e-06" ixz="4.72738e-07" iyy="9.55349e-05" iyz="1.08196e-05" izz="0.000167377"/>
    </inertial>
  </link>
  <link name="L_SHR">
    <!-- S1 LARM_JOINT[3], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00270991 0.00160227 -0.00209019" rpy="0.0 0.0 0.0"/>
      <mass value="0.1965"/>
      <inertia ixx="6.51094e-05" ixy="1.24947e-07" ixz="1.66316e-06" iyy="5.30426e-05" iyz="-5.66321e-07" izz="6.81049e-05"/>
    </inertial>
  </link>
  <link name="L_EB">
    <!-- S1 LARM_JOINT[4], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.000962091 0.0664766 0.000558629" rpy="0.0 0.0 0.0"/>
      <mass value="0.216"/>
      <inertia ixx="0.00035907" ixy="-7.34962e-07" ixz="-7.2663e-07" iyy="0.000103303" iyz="-2.22301e-05" izz="0.000335228"/>
    </inertial>
  </link>
  <link name="L_WR">
    <!-- A4 placeholder (no S1 entry; keeps the mass matrix regular) -->
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-09" ixy="0.0" ixz="0.0" iyy="1e-09" iyz="0.0" izz="1e-09"/>
    </inertial>
  </link>
  <link name="L_HAND"/>
  <link name="R_LR">
    <!-- S1 RLEG_JOINT[1], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.003015 -0.0022399 0.0335846" rpy="0.0 0.0 0.0"/>
      <mass value="0.0587"/>
      <inertia ixx="5.98251e-05" ixy="4.07692e-07" ixz="5.70458e-06" iyy="4.32046e-05" iyz="-2.93763e-06" izz="2.95761e-05"/>
    </inertial>
  </link>
  <link name="R_LAA">
    <!-- S1 RLEG_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00272697 0.00113482 0.0023778" rpy="0.0 0.0 0.0"/>
      <mass value="0.21"/>
      <inertia ixx="6.94143e-05" ixy="-8.93597e-07" ixz="4.50011e-07" iyy="5.87096e-05" iyz="5.13879e-07" izz="5.47365e-05"/>
    </inertial>
  </link>
  <link name="R_LFE">
    <!-- S1 RLEG_JOINT[3], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0698208 0.00616508 -0.00326392" rpy="0.0 0.0 0.0"/>
      <mass value="0.519"/>
      <inertia ixx="0.000333437" ixy="-1.0466e-05" ixz="2.86176e-05" iyy="0.000715435" iyz="-1.85334e-05" izz="0.000669659"/>
    </inertial>
  </link>
  <link name="R_KN">
    <!-- S1 RLEG_JOINT[4], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0508521 0.00536785 -0.0046975" rpy="0.0 0.0 0.0"/>
      <mass value="0.328"/>
      <inertia ixx="0.000214004" ixy="-2.63054e-05" ixz="-1.52711e-05" iyy="0.000334738" iyz="-9.48167e-06" izz="0.000273483"/>
    </inertial>
  </link>
  <link name="R_AFE">
    <!-- S1 RLEG_JOINT[5], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.00293669 0.00366853 -0.00133746" rpy="0.0 0.0 0.0"/>
      <mass value="0.195"/>
      <inertia ixx="6.35459e-05" ixy="2.9698e-07" ixz="-5.8574e-07" iyy="5.2975e-05" iyz="-9.54911e-07" izz="5.27906e-05"/>
    </inertial>
  </link>
  <link name="R_AAA">
    <!-- S1 RLEG_JOINT[6], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0292236 0.00324167 0.00827642" rpy="0.0 0.0 0.0"/>
      <mass value="0.154"/>
      <inertia ixx="0.000219262" ixy="3.30179e-06" ixz="1.63411e-05" iyy="0.00017831" iyz="-3.47988e-06" izz="8.20349e-05"/>
    </inertial>
  </link>
  <link name="R_FOOT"/>
  <link name="L_LR">
    <!-- S1 LLEG_JOINT[1], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.00300449 -0.00225088 0.0335846" rpy="0.0 0.0 0.0"/>
      <mass value="0.0587"/>
      <inertia ixx="5.98222e-05" ixy="-3.85905e-07" ixz="-5.71594e-06" iyy="4.32083e-05" iyz="-2.91155e-06" izz="2.95769e-05"/>
    </inertial>
  </link>
  <link name="L_LAA">
    <!-- S1 LLEG_JOINT[2], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.00271179 -0.00124723 0.00238665" rpy="0.0 0.0 0.0"/>
      <mass value="0.21"/>
      <inertia ixx="6.93238e-05" ixy="5.11967e-07" ixz="4.43105e-07" iyy="5.85697e-05" iyz="-6.18331e-07" izz="5.45564e-05"/>
    </inertial>
  </link>
  <link name="L_LFE">
    <!-- S1 LLEG_JOINT[3], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0699224 0.00627642 0.00331502" rpy="0.0 0.0 0.0"/>
      <mass value="0.519"/>
      <inertia ixx="0.000333124" ixy="-1.04299e-05" ixz="-2.93471e-05" iyy="0.000714361" iyz="2.11288e-05" izz="0.000669044"/>
    </inertial>
  </link>
  <link name="L_KN">
    <!-- S1 LLEG_JOINT[4], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0508386 0.00537031 0.00487773" rpy="0.0 0.0 0.0"/>
      <mass value="0.328"/>
      <inertia ixx="0.000210989" ixy="-2.62826e-05" ixz="1.58357e-05" iyy="0.000331772" iyz="8.60718e-06" izz="0.000273517"/>
    </inertial>
  </link>
  <link name="L_AFE">
    <!-- S1 LLEG_JOINT[5], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="0.00292057 0.00369219 0.00119731" rpy="0.0 0.0 0.0"/>
      <mass value="0.195"/>
      <inertia ixx="6.35542e-05" ixy="2.67585e-07" ixz="8.6738e-07" iyy="5.3146e-05" iyz="8.92463e-07" izz="5.26905e-05"/>
    </inertial>
  </link>
  <link name="L_AAA">
    <!-- S1 LLEG_JOINT[6], mm and kg*mm^2 converted to SI -->
    <inertial>
      <origin xyz="-0.0292236 -0.0033462 0.00827642" rpy="0.0 0.0 0.0"/>
      <mass value="0.154"/>
      <inertia ixx="0.000219156" ixy="-2.72205e-06" ixz="1.63411e-05" iyy="0.00017831" iyz="2.84694e-06" izz="8.19287e-05"/>
    </inertial>
  </link>
  <link name="L_FOOT"/>

  <!-- ===== joints (depth-first from WAIST) ===== -->
  <joint name="WAIST_CHEST_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; NOTE S7 maxtorque says 1.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="WAIST"/>
    <child link="CHEST"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="0.0" upper="0.6108652381980153" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="CHEST_H_PAN_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: A1 assumption: no source; same class as S6 [1.5, 3]; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="CHEST"/>
    <child link="H_PAN"/>
    <origin xyz="-0.035 0.0 0.125" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="H_PAN_H_TILT_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: A1 assumption: no source; same class as S6 [1.5, 3]; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="H_PAN"/>
    <child link="H_TILT"/>
    <origin xyz="0.015 0.0 0.103" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-0.7853981633974483" upper="0.2617993877991494" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="H_TILT_H_ROLL_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: A1 assumption: no source; same class as S6 [1.5, 3]; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="H_TILT"/>
    <child link="H_ROLL"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="H_ROLL_HEAD_joint" type="fixed">
    <!-- S3 -->
    <parent link="H_ROLL"/>
    <child link="HEAD"/>
    <origin xyz="0.0 -0.07 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="H_ROLL_EYE_joint" type="fixed">
    <!-- S3 -->
    <parent link="H_ROLL"/>
    <child link="EYE"/>
    <origin xyz="0.06 0.004 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="CHEST_R_SFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="CHEST"/>
    <child link="R_SFE"/>
    <origin xyz="-0.035 -0.111 0.125" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="2.443460952792061" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_SFE_R_SAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_SFE"/>
    <child link="R_SAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="0.0" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_SAA_R_SHR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_SAA"/>
    <child link="R_SHR"/>
    <origin xyz="0.0 -0.111 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_SHR_R_EB_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_SHR"/>
    <child link="R_EB"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.007128639793479" upper="0.0" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_EB_R_WR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [0.28, 0.36], 2nd value; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_EB"/>
    <child link="R_WR"/>
    <origin xyz="0.0 0.0478 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.36" velocity="5.0"/>
  </joint>
  <joint name="R_WR_R_HAND_joint" type="fixed">
    <!-- S3 -->
    <parent link="R_WR"/>
    <child link="R_HAND"/>
    <origin xyz="0.0 0.0 -0.055" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="CHEST_L_SFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="CHEST"/>
    <child link="L_SFE"/>
    <origin xyz="-0.035 0.111 0.125" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="2.443460952792061" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_SFE_L_SAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_SFE"/>
    <child link="L_SAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="0.0" upper="1.5707963267948966" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_SAA_L_SHR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_SAA"/>
    <child link="L_SHR"/>
    <origin xyz="0.0 -0.111 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5882496193148399" upper="1.5882496193148399" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_SHR_L_EB_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_SHR"/>
    <child link="L_EB"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.007128639793479" upper="0.0" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_EB_L_WR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [0.28, 0.36], 2nd value; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_EB"/>
    <child link="L_WR"/>
    <origin xyz="0.0 0.0478 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="0.36" velocity="5.0"/>
  </joint>
  <joint name="L_WR_L_HAND_joint" type="fixed">
    <!-- S3 -->
    <parent link="L_WR"/>
    <child link="L_HAND"/>
    <origin xyz="0.0 0.0 0.055" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="WAIST_R_LR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="WAIST"/>
    <child link="R_LR"/>
    <origin xyz="-0.035 -0.055 0.039" rpy="-1.5707963267948966 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="0.5235987755982988" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_LR_R_LAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_LR"/>
    <child link="R_LAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="0.3490658503988659" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="R_LAA_R_LFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_LAA"/>
    <child link="R_LFE"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.3962634015954636" upper="1.2217304763960306" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_LFE_R_KN_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_LFE"/>
    <child link="R_KN"/>
    <origin xyz="-0.105 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="0.08726646259971647" upper="2.2689280275926285" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="R_KN_R_AFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_KN"/>
    <child link="R_AFE"/>
    <origin xyz="-0.105 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="R_AFE_R_AAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="R_AFE"/>
    <child link="R_AAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.4363323129985824" upper="0.4363323129985824" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="R_AAA_R_FOOT_joint" type="fixed">
    <!-- xyz S3; rpy A5 (z up, x forward at q = 0) -->
    <parent link="R_AAA"/>
    <child link="R_FOOT"/>
    <origin xyz="-0.04 0.005 0.014" rpy="3.141592653589793 -1.5707963267948966 0.0"/>
  </joint>
  <joint name="WAIST_L_LR_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="WAIST"/>
    <child link="L_LR"/>
    <origin xyz="-0.035 -0.055 -0.039" rpy="-1.5707963267948966 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="1.5707963267948966" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_LR_L_LAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_LR"/>
    <child link="L_LAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.3490658503988659" upper="0.5235987755982988" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="L_LAA_L_LFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_LAA"/>
    <child link="L_LFE"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.3962634015954636" upper="1.2217304763960306" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_LFE_L_KN_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_LFE"/>
    <child link="L_KN"/>
    <origin xyz="-0.105 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="0.08726646259971647" upper="2.2689280275926285" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="L_KN_L_AFE_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [2, 4.5], 2nd value; S7 maxtorque 4.5; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_KN"/>
    <child link="L_AFE"/>
    <origin xyz="-0.105 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="4.5" velocity="5.0"/>
  </joint>
  <joint name="L_AFE_L_AAA_joint" type="revolute">
    <!-- origin, axis, limits: S3; effort: S6 pair [1.5, 3], 2nd value; S7 maxtorque 3; velocity: A2 assumption: Webots HOAP-2 model value -->
    <parent link="L_AFE"/>
    <child link="L_AAA"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.4363323129985824" upper="0.4363323129985824" effort="3.0" velocity="5.0"/>
  </joint>
  <joint name="L_AAA_L_FOOT_joint" type="fixed">
    <!-- xyz S3; rpy A5 (z up, x forward at q = 0) -->
    <parent link="L_AAA"/>
    <child link="L_FOOT"/>
    <origin xyz="-0.04 -0.005 0.014" rpy="3.141592653589793 -1.5707963267948966 0.0"/>
  </joint>
</robot>
