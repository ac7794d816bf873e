<?xml version="1.0"?>
<!--
  The calibrated kr270.xml (SHA-256 337ef4c2c1b4bd2810a22aaabec6e50e84d79ee230c1af935f724282427e04e7) as identified in scenario 'geometric' (9 parameters), written by the testbed's export-model command. Lengths in [m], angles in [rad].
  
  JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S: at joint values q this file puts the targets where the identified model puts them at model angles q (identified.csv's plans and measurements hold the controller's angles q_c; this robot's controller shows the model's angles, q = q_c).
  
  Applied: the identified placements of the bodies link_2, link_3, link_4, link_5, link_6; the zero offsets of a2, a3, a4, a5, a6, baked into their links (each turned by its offset about its joint's axis through the anchor, or moved along a slide's axis).
  
  Joint stiffness [N*m/rad] ([N/m] for a slide), 1/k of the identified compliance k; inf: held rigid (its compliance not identified):
    a1 inf, a2 inf, a3 inf, a4 inf, a5 inf, a6 inf.
  URDF has no stiffness element: it is stated here and in a comment inside each joint (testbed:stiffness_Nm_per_rad); the spring holds stiffness (q_command - q) at the joint.
  
  Weight: none. The model was identified without the arm's weight (its joint springs answer the external loads alone).
  
  Tracker: the model was identified in the base frame; no tracker placement.
-->
<robot name="kr270_calibrated">
  <mujoco><compiler fusestatic="false" discardvisual="false" strippath="false"/></mujoco>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="geom2_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="orange"><color rgba="0.96 0.45 0.05 1"/></material>
  <material name="geom7_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom8_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom9_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom13_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom20_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom21_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom22_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom26_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom27_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom30_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom32_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom36_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom37_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="geom38_color"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="world">
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.1" rpy="0.0 -0.0 0.0"/>
      <mass value="300.0"/>
      <inertia ixx="20.0" ixy="0" ixz="0" iyy="20.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="1.0 1.0 0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 0.1" rpy="0.0 -0.0 0.0"/>
      <geometry><cylinder radius="0.42" length="0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.1" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="1.0 1.0 0.2"/></geometry>
    </collision>
  </link>
  <joint name="base_link_fixed" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.1 0.0 -0.25" rpy="0.0 -0.0 0.0"/>
      <mass value="400.0"/>
      <inertia ixx="35.0" ixy="0" ixz="0" iyy="40.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 0.0"/>
      <geometry><cylinder radius="0.4" length="0.18"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.15 0.0 -0.15000000000000002" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="0.6 0.52 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.25 -0.36 0.0" rpy="-1.5707963267948963 -0.0 0.0"/>
      <geometry><cylinder radius="0.13" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.22 0.0 -0.050000000000000044" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="0.24 0.2 0.32"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="0.8 0.8 0.18"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.055 0.0 -0.12" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="0.79 0.52 0.46"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.25 -0.36 0.0" rpy="0.0 -0.0 0.0"/>
      <geometry><box size="0.26 0.24 0.26"/></geometry>
    </collision>
  </link>
  <joint name="a1" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 0.0 0.675" rpy="0.0 -0.0 0.0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="17000.0" velocity="1.8325957145940461"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.49999999999999983 0.0 0.0" rpy="0.0 7.234747065665745e-20 0.0"/>
      <mass value="220.0"/>
      <inertia ixx="3.0" ixy="0" ixz="0" iyy="30.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="-5.551115123125783e-17 0.14 0.0" rpy="-1.5707963267948966 7.234747065665747e-20 5.421010862427523e-20"/>
      <geometry><cylinder radius="0.22" length="0.28"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.575 0.17 0.0" rpy="0.0 7.234747065665745e-20 0.0"/>
      <geometry><box size="1.0 0.22 0.3"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="1.15 0.14 1.1102230246251565e-16" rpy="-1.5707963267948966 7.234747065665747e-20 5.421010862427523e-20"/>
      <geometry><cylinder radius="0.2" length="0.26"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.5649999999999997 0.14 0.0" rpy="0.0 7.234747065665745e-20 0.0"/>
      <geometry><box size="1.57 0.28 0.44"/></geometry>
    </collision>
  </link>
  <joint name="a2" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.3508151847161207 0.0 0.0" rpy="0.0 0.0008233536807682694 0.0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.443460952792061" upper="-0.08726646259971647" effort="28000.0" velocity="1.7627825445142729"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.19999999999999996 0.0 -0.030000000000000027" rpy="0.0 4.08407888029421e-20 0.0"/>
      <mass value="180.0"/>
      <inertia ixx="6.0" ixy="0" ixz="0" iyy="12.0" iyz="0" izz="12.0"/>
    </inertial>
    <visual>
      <origin xyz="0.04999999999999982 -0.02 0.0" rpy="0.0 4.08407888029421e-20 0.0"/>
      <geometry><box size="0.44 0.36 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.44999999999999996 0.0 -0.041000000000000036" rpy="-0.0 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.17" length="0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.04999999999999982 -0.26 0.0" rpy="-1.5707963267948966 4.084095120880142e-20 1.0842021724855043e-19"/>
      <geometry><cylinder radius="0.11" length="0.28"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.26000000000000023 0.08 0.07999999999999985" rpy="-0.0 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.26000000000000023 -0.08 0.07999999999999985" rpy="-0.0 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.2599999999999998 0.0 -0.08000000000000007" rpy="-0.0 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.05499999999999994 -0.02 -1.1102230246251565e-16" rpy="0.0 4.08407888029421e-20 0.0"/>
      <geometry><box size="0.65 0.36 0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.44999999999999996 0.0 -0.041000000000000036" rpy="0.0 4.08407888029421e-20 0.0"/>
      <geometry><box size="0.4 0.34 0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04999999999999982 -0.26 0.0" rpy="0.0 4.08407888029421e-20 0.0"/>
      <geometry><box size="0.22 0.28 0.22"/></geometry>
    </collision>
  </link>
  <joint name="a3" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="1.1497835792209428 0.0 0.0" rpy="0.0 0.0004005457628437807 0.0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0943951023931953" upper="2.705260340591211" effort="13000.0" velocity="1.8675022996339325"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="-0.3500000000000001 -5.421010862427522e-20 1.1102230246251565e-16" rpy="-6.865473980708168e-20 1.0797452122348789e-19 5.735142389338892e-23"/>
      <mass value="80.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="4.0" iyz="0" izz="4.0"/>
    </inertial>
    <visual>
      <origin xyz="-0.4700000000000002 -5.421010862427522e-20 1.1102230246251565e-16" rpy="4.825343928646498e-21 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.14" length="0.56"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.10000000000000009 0.12999999999999998 0.0" rpy="-6.865473980708168e-20 1.0797452122348789e-19 5.735142389338892e-23"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.10000000000000009 -0.13 0.0" rpy="-6.865473980708168e-20 1.0797452122348789e-19 5.735142389338892e-23"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.4700000000000002 -5.421010862427522e-20 1.1102230246251565e-16" rpy="-6.865473980708168e-20 1.0797452122348789e-19 5.735142389338892e-23"/>
      <geometry><box size="0.56 0.28 0.28"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.10000000000000009 0.0 0.0" rpy="-6.865473980708168e-20 1.0797452122348789e-19 5.735142389338892e-23"/>
      <geometry><box size="0.2 0.32 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a4" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="1.1998186281801304 0.0 -0.04047295439248533" rpy="-0.0007522084803594065 2.57681223300043e-19 0.0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="2800.0" velocity="2.129301687433082"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.06000000000000005 0.0 0.0" rpy="-2.4452087421737726e-20 3.0323695506285323e-19 1.3179555316633518e-22"/>
      <mass value="30.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <origin xyz="0.0 5.421010862427522e-20 0.0" rpy="-1.5707963267948966 8.639687356552305e-20 1.923868602703286e-20"/>
      <geometry><cylinder radius="0.1" length="0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.09999999999999964 0.0 0.0" rpy="-2.4452087421737726e-20 3.0323695506285323e-19 1.3179555316633518e-22"/>
      <geometry><box size="0.16 0.16 0.16"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.040000000000000036 5.421010862427522e-20 0.0" rpy="-2.4452087421737726e-20 3.0323695506285323e-19 1.3179555316633518e-22"/>
      <geometry><box size="0.28 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a5" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 0.0 0.0" rpy="3.976525713424129e-20 0.00041623217262248087 -4.602778447697617e-23"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.138028333693054" upper="2.138028333693054" effort="2800.0" velocity="1.9722220547535925"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0.2150000000000003 0.0 0.0" rpy="5.489579816676762e-20 -8.711202842851796e-20 1.2281501767623019e-22"/>
      <mass value="8.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <origin xyz="0.2150000000000003 0.0 0.0" rpy="3.1712588302494575e-20 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.09" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.2150000000000003 0.0 0.0" rpy="5.489579816676762e-20 -8.711202842851796e-20 1.2281501767623019e-22"/>
      <geometry><box size="0.05 0.18 0.18"/></geometry>
    </collision>
  </link>
  <joint name="a6" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 5.421010862427522e-20 0.0" rpy="7.988230791386258e-05 3.0323695506285323e-19 1.3179555316633518e-22"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="540.0" velocity="3.0543261909900767"/>
  </joint>
  <link name="tool0">
    <inertial>
      <origin xyz="0.040000000000000036 -1.6263032587282567e-19 0.11999999999999966" rpy="6.689187345010103e-23 -5.200388531133181e-20 1.886322033692813e-19"/>
      <mass value="3.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="1.1102230246251565e-16 -1.0842021724855044e-19 0.009999999999999787" rpy="6.689187345010103e-23 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><cylinder radius="0.06" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1102230246251565e-16 -1.0842021724855044e-19 0.10999999999999988" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><cylinder radius="0.018" length="0.18000000000000002"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1099183009235235e-16 1.0917936484278818e-17 0.1999999999999999" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1105277483267895e-16 -1.1134776918775919e-17 0.01999999999999985" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.050000000000000155 -1.0842021724855044e-19 0.21499999999999986" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><cylinder radius="0.018" length="0.1044030650891055"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.10000000000000017 -9.759479693935742e-20 0.22999999999999987" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.3877787807814457e-16 -1.1924563755774348e-19 0.19999999999999984" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="1.1102230246251565e-16 -1.0842021724855044e-19 0.009999999999999787" rpy="6.689187345010103e-23 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><box size="0.12 0.12 0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1102230246251565e-16 -1.0842021724855044e-19 0.10999999999999988" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><cylinder radius="0.02" length="0.18000000000000002"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1099183009235235e-16 1.0917936484278818e-17 0.1999999999999999" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1105277483267895e-16 -1.1134776918775919e-17 0.01999999999999985" rpy="3.141592653589793 -5.200388531133181e-20 1.886322033692813e-19"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.050000000000000155 -1.0842021724855044e-19 0.21999999999999975" rpy="-3.141592653589793 -1.190289949682532 -3.141592653589793"/>
      <geometry><cylinder radius="0.03" length="0.10770329614269009"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.10000000000000014 -1.0226487318517582e-19 0.23999999999999974" rpy="-3.141592653589793 -1.190289949682532 -3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.5959455978986625e-16 -1.1457556131192508e-19 0.19999999999999976" rpy="-3.141592653589793 -1.190289949682532 -3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="tool0_fixed" type="fixed">
    <origin xyz="0.2400000000000002 0.0 0.0" rpy="3.1712588302494575e-20 1.5707963267948966 0.0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
  <link name="attachment_site"/>
  <joint name="attachment_site_site" type="fixed">
    <origin xyz="1.1102230246251565e-16 -1.0842021724855044e-19 0.0" rpy="6.689187345010103e-23 -5.200388531133181e-20 1.886322033692813e-19"/>
    <parent link="tool0"/>
    <child link="attachment_site"/>
  </joint>
  <link name="smr"/>
  <joint name="smr_site" type="fixed">
    <origin xyz="0.10000000000000009 -1.0842021724855044e-19 0.25" rpy="6.689187345010103e-23 -5.200388531133181e-20 1.886322033692813e-19"/>
    <parent link="tool0"/>
    <child link="smr"/>
  </joint>
</robot>
