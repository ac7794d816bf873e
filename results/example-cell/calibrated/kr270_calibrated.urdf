<?xml version="1.0"?>
<!--
  The calibrated kr270.xml (SHA-256 337ef4c2c1b4bd2810a22aaabec6e50e84d79ee230c1af935f724282427e04e7) as identified in scenario 'cell' (22 parameters), written by the testbed's export-model command. Lengths in [m], angles in [rad].
  
  JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S: at joint values q this file puts the targets where the identified model puts them at model angles q (identified.csv's plans and measurements hold the controller's angles q_c; this robot's controller shows the model's angles, q = q_c).
  
  Applied: the identified placements of the bodies link_1, link_2, link_3, link_4, link_5, link_6, tool0; the zero offsets of a1, a2, a3, a4, a5, a6, baked into their links (each turned by its offset about its joint's axis through the anchor, or moved along a slide's axis); the identified positions of the target sites smr.
  Held at nominal, merged into identified parameters: base.z_mm into d1, base.rot_z_rad into theta1, smr.y_mm into theta6, smr.z_mm into d6.
  
  Joint stiffness [N*m/rad] ([N/m] for a slide), 1/k of the identified compliance k; inf: held rigid (its compliance not identified):
    a1 inf, a2 3345097.1928270804, a3 2461979.786196852, a4 270057.84439938655, a5 300927.3646497637, a6 114553.70014437243.
  URDF has no stiffness element: it is stated here and in a comment inside each joint (testbed:stiffness_Nm_per_rad); the spring holds stiffness (q_command - q) at the joint.
  
  Weight: gravity [0.0, 0.0, -9.81] [m/s^2] in the base frame; the calibration tool's 5.0 kg at [100.0, 0.0, 250.0] [mm] in tool0, replacing that body's mass and centre of mass (its rotational inertia kept); the weight compensator on a2, a torsion spring applying -777.8349 + -2188.62815 (q - -1.5715045291512304) [N*m] at joint value q (URDF has no spring element: apply it as a joint torque).
  
  Tracker: the link 'tracker', fixed to the root link, the tracker frame at its identified placement in the base frame (4x4, [mm]): [[ 9.9998756070889572e-01, -3.6330743784725670e-05, -4.9876956151405343e-03,  3.4840536841128146e+03], [ 1.3552886684487346e-20,  9.9997347218884736e-01, -7.2838807362930616e-03, -2.0213736470671320e+03], [ 4.9878279312979574e-03,  7.2837901299802150e-03,  9.9996103322773022e-01,  1.5027125105706266e+03], [ 0.0000000000000000e+00,  0.0000000000000000e+00,  0.0000000000000000e+00,  1.0000000000000000e+00]].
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
      <origin xyz="0.10000000000000002 1.8881446274497248e-20 -0.25" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <mass value="400.0"/>
      <inertia ixx="35.0" ixy="0" ixz="0" iyy="40.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><cylinder radius="0.4" length="0.18"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.15 -8.009992279565268e-20 -0.1499999999999999" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><box size="0.6 0.52 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.25 -0.36 0.0" rpy="-1.5707963267948966 -0.0 -2.4488890575540657e-19"/>
      <geometry><cylinder radius="0.13" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.22000000000000003 -1.716351926832228e-19 -0.050000000000000044" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><box size="0.24 0.2 0.32"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><box size="0.8 0.8 0.18"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05500000000000001 4.29087981708057e-20 -0.12" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><box size="0.79 0.52 0.46"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.25 -0.36 0.0" rpy="0.0 -0.0 -2.4488890575540657e-19"/>
      <geometry><box size="0.26 0.24 0.26"/></geometry>
    </collision>
  </link>
  <joint name="a1" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 0.0 0.6795203233295459" rpy="0.0 -0.0 -0.00831710110521547"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="17000.0" velocity="1.8325957145940461"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.5000000000000002 -1.1699830109917407e-18 0.0" rpy="-1.0356444658378249e-21 -1.930385914350554e-19 -1.3477304796130415e-18"/>
      <mass value="220.0"/>
      <inertia ixx="3.0" ixy="0" ixz="0" iyy="30.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.14000000000000004 0.0" rpy="-1.5707963267948966 -6.267193516728166e-19 3.869929963637651e-19"/>
      <geometry><cylinder radius="0.22" length="0.28"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.5750000000000002 0.17 0.0" rpy="-1.0356444658378249e-21 -1.930385914350554e-19 -1.3477304796130415e-18"/>
      <geometry><box size="1.0 0.22 0.3"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="1.1500000000000006 0.14000000000000004 -1.1102230246251565e-16" rpy="-1.5707963267948966 -6.267193516728166e-19 3.869929963637651e-19"/>
      <geometry><cylinder radius="0.2" length="0.26"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.5650000000000002 0.14 -1.1102230246251565e-16" rpy="-1.0356444658378249e-21 -1.930385914350554e-19 -1.3477304796130415e-18"/>
      <geometry><box size="1.57 0.28 0.44"/></geometry>
    </collision>
  </link>
  <joint name="a2" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 3345097.1928270804 N*m/rad (compliance 2.989449759918212e-07 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="0.3495321002565107 -6.245211152860915e-20 0.0" rpy="-4.235165798346384e-22 0.0007082023563337519 -1.3477314174405442e-18"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.443460952792061" upper="-0.08726646259971647" effort="28000.0" velocity="1.7627825445142729"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.19999999999999996 -1.114369917459476e-18 -0.029999999999999916" rpy="-8.101329740652393e-23 -1.150781829949556e-19 -1.1041714322677044e-18"/>
      <mass value="180.0"/>
      <inertia ixx="6.0" ixy="0" ixz="0" iyy="12.0" iyz="0" izz="12.0"/>
    </inertial>
    <visual>
      <origin xyz="0.050000000000000044 -0.020000000000000004 1.1102230246251565e-16" rpy="-8.101329740652393e-23 -1.150781829949556e-19 -1.1041714322677044e-18"/>
      <geometry><box size="0.44 0.36 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.44999999999999996 -4.307382636119396e-18 -0.040999999999999925" rpy="-6.304920450259629e-19 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.17" length="0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.050000000000000044 -0.25999999999999995 1.1102230246251565e-16" rpy="-1.5707963267948963 2.1018234286588963e-19 6.3049204502596285e-19"/>
      <geometry><cylinder radius="0.11" length="0.28"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.2599999999999998 0.08 0.08000000000000007" rpy="-6.304920450259629e-19 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.26 -0.08000000000000002 0.08000000000000007" rpy="-6.304920450259629e-19 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.26 -2.8453349577925967e-18 -0.07999999999999996" rpy="-6.304920450259629e-19 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.05500000000000016 -0.02 0.0" rpy="-8.101329740652393e-23 -1.150781829949556e-19 -1.1041714322677044e-18"/>
      <geometry><box size="0.65 0.36 0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.44999999999999996 -4.307382636119396e-18 -0.040999999999999925" rpy="-8.101329740652393e-23 -1.150781829949556e-19 -1.1041714322677044e-18"/>
      <geometry><box size="0.4 0.34 0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.050000000000000044 -0.25999999999999995 1.1102230246251565e-16" rpy="-8.101329740652393e-23 -1.150781829949556e-19 -1.1041714322677044e-18"/>
      <geometry><box size="0.22 0.28 0.22"/></geometry>
    </collision>
  </link>
  <joint name="a3" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 2461979.786196852 N*m/rad (compliance 4.0617717724837693e-07 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="1.1503969320233174 -1.803357965571392e-18 0.0" rpy="4.280030863471489e-22 0.00017160158978761012 -2.9509168986425957e-18"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0943951023931953" upper="2.705260340591211" effort="13000.0" velocity="1.8675022996339325"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="-0.3500000000000001 -2.168404344971009e-19 0.0" rpy="-3.7933226316668355e-20 1.7200220870093614e-20 -1.8188946203879102e-18"/>
      <mass value="80.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="4.0" iyz="0" izz="4.0"/>
    </inertial>
    <visual>
      <origin xyz="-0.46999999999999975 4.9873299934333204e-18 0.0" rpy="1.861600402786894e-18 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.14" length="0.56"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.09999999999999964 0.13000000000000003 0.0" rpy="-3.7933226316668355e-20 1.7200220870093614e-20 -1.8188946203879102e-18"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.09999999999999964 -0.12999999999999998 0.0" rpy="-3.7933226316668355e-20 1.7200220870093614e-20 -1.8188946203879102e-18"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.46999999999999975 4.9873299934333204e-18 0.0" rpy="-3.7933226316668355e-20 1.7200220870093614e-20 -1.8188946203879102e-18"/>
      <geometry><box size="0.56 0.28 0.28"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.10000000000000009 -3.2526065174565133e-19 0.0" rpy="-3.7933226316668355e-20 1.7200220870093614e-20 -1.8188946203879102e-18"/>
      <geometry><box size="0.2 0.32 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a4" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 270057.84439938655 N*m/rad (compliance 3.7029103976743124e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="1.2004317982812118 -4.535738535300916e-18 -0.04101449183945327" rpy="-0.0008398539828212154 -6.658049669609221e-21 6.3055204370910255e-19"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="2800.0" velocity="2.129301687433082"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.06000000000000005 -2.0599841277224584e-18 0.0" rpy="1.396059967400133e-20 -1.4263144513751298e-20 1.114101454416612e-18"/>
      <mass value="30.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <origin xyz="4.440892098500626e-16 -1.1926223897340549e-18 0.0" rpy="-1.5707963267948963 1.0428335637649917e-18 -6.196585109477083e-19"/>
      <geometry><cylinder radius="0.1" length="0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.10000000000000009 -3.2526065174565133e-19 -1.1102230246251565e-16" rpy="1.396059967400133e-20 -1.4263144513751298e-20 1.114101454416612e-18"/>
      <geometry><box size="0.16 0.16 0.16"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.040000000000000036 -2.927345865710862e-18 0.0" rpy="1.396059967400133e-20 -1.4263144513751298e-20 1.114101454416612e-18"/>
      <geometry><box size="0.28 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a5" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 300927.3646497637 N*m/rad (compliance 3.3230610355553963e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 1.0842021724855044e-18 0.0" rpy="-3.793323444107166e-20 -0.0006544866687450377 3.0267246635851053e-19"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.138028333693054" upper="2.138028333693054" effort="2800.0" velocity="1.9722220547535925"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0.2150000000000003 3.469446951953614e-18 0.0" rpy="2.919034692672545e-19 -6.363769001461647e-21 1.5087626540812582e-18"/>
      <mass value="8.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <origin xyz="0.2150000000000003 3.469446951953614e-18 0.0" rpy="-3.038955077432845e-19 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.09" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.2150000000000003 3.469446951953614e-18 0.0" rpy="2.919034692672545e-19 -6.363769001461647e-21 1.5087626540812582e-18"/>
      <geometry><box size="0.05 0.18 0.18"/></geometry>
    </collision>
  </link>
  <joint name="a6" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 114553.70014437243 N*m/rad (compliance 8.729530331536184e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="4.440892098500626e-16 -1.1926223897340549e-18 0.0" rpy="-0.008086319656319202 -1.4263144513751298e-20 2.848771990834216e-18"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="540.0" velocity="3.0543261909900767"/>
  </joint>
  <link name="tool0">
    <inertial>
      <origin xyz="0.10000000000000009 0.0 0.25" rpy="-5.069292509645778e-19 2.80890151998747e-20 1.4428200067095526e-18"/>
      <mass value="5.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="1.1102230246251565e-16 -2.6020852139652106e-18 0.009999999999999787" rpy="-5.069292509645778e-19 2.80890151998747e-20 1.4428200067095526e-18"/>
      <geometry><cylinder radius="0.06" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1102230246251565e-16 -3.469446951953614e-18 0.10999999999999943" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><cylinder radius="0.018" length="0.18000000000000002"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1097079542499323e-16 7.652446338179959e-18 0.19999999999999946" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="1.1107380950003808e-16 -1.4591340242087187e-17 0.01999999999999942" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.050000000000000044 -2.6020852139652106e-18 0.21499999999999986" rpy="3.141592653589793 -1.2793395323170293 3.141592653589793"/>
      <geometry><cylinder radius="0.018" length="0.1044030650891055"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.10000000000000003 -2.589544786268602e-18 0.22999999999999987" rpy="3.141592653589793 -1.2793395323170293 3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="4.85722573273506e-17 -2.6146256416618192e-18 0.19999999999999984" rpy="3.141592653589793 -1.2793395323170293 3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="1.1102230246251565e-16 -2.6020852139652106e-18 0.009999999999999787" rpy="-5.069292509645778e-19 2.80890151998747e-20 1.4428200067095526e-18"/>
      <geometry><box size="0.12 0.12 0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1102230246251565e-16 -3.469446951953614e-18 0.10999999999999943" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><cylinder radius="0.02" length="0.18000000000000002"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1097079542499323e-16 7.652446338179959e-18 0.19999999999999946" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.1107380950003808e-16 -1.4591340242087187e-17 0.01999999999999942" rpy="3.141592653589793 -5.140120710428775e-19 1.4428200067095526e-18"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.050000000000000044 -1.734723475976807e-18 0.2199999999999993" rpy="-3.141592653589793 -1.1902899496825319 3.141592653589793"/>
      <geometry><cylinder radius="0.03" length="0.10770329614269009"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.10000000000000006 -1.6396252493774693e-18 0.2399999999999993" rpy="-3.141592653589793 -1.1902899496825319 3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="2.7755575615628914e-17 -1.829821702576145e-18 0.19999999999999932" rpy="-3.141592653589793 -1.1902899496825319 3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="tool0_fixed" type="fixed">
    <origin xyz="0.2413864483621504 2.6020852139652106e-18 0.0" rpy="-3.038955077432845e-19 1.5707963267948966 0.0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
  <link name="attachment_site"/>
  <joint name="attachment_site_site" type="fixed">
    <origin xyz="1.1102230246251565e-16 -8.673617379884035e-19 -4.440892098500626e-16" rpy="-5.069292509645778e-19 2.80890151998747e-20 1.4428200067095526e-18"/>
    <parent link="tool0"/>
    <child link="attachment_site"/>
  </joint>
  <link name="smr"/>
  <joint name="smr_site" type="fixed">
    <origin xyz="0.09928416373017579 1.734723475976807e-18 0.24999999999999956" rpy="-5.069292509645778e-19 2.80890151998747e-20 1.4428200067095526e-18"/>
    <parent link="tool0"/>
    <child link="smr"/>
  </joint>
  <link name="tracker"/>
  <joint name="tracker_placement" type="fixed">
    <origin xyz="3.4840536841128147 -2.021373647067132 1.5027125105706265" rpy="0.007283945145447394 -0.00498784861308207 1.355305527488726e-20"/>
    <parent link="world"/>
    <child link="tracker"/>
  </joint>
</robot>
