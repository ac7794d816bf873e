<?xml version="1.0"?>
<!--
  The calibrated kr270.xml (SHA-256 337ef4c2c1b4bd2810a22aaabec6e50e84d79ee230c1af935f724282427e04e7) as identified in scenario 'cell' (22 parameters), written by the testbed's export-model command. Lengths in [m], angles in [rad].
  
  JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S: at joint values q this file puts the targets where the identified model puts them at model angles q (identified.csv's plans and measurements hold the controller's angles q_c; this robot's controller shows the model's angles, q = q_c).
  
  Applied: the identified placements of the bodies link_1, link_2, link_3, link_4, link_5, link_6, tool0; the zero offsets of a1, a2, a3, a4, a5, a6, baked into their links (each turned by its offset about its joint's axis through the anchor, or moved along a slide's axis); the identified positions of the target sites smr.
  Held at nominal, merged into identified parameters: base.z_mm into d1, base.rot_z_rad into theta1, smr.y_mm into theta6, smr.z_mm into d6.
  
  Joint stiffness [N*m/rad] ([N/m] for a slide), 1/k of the identified compliance k; inf: held rigid (its compliance not identified):
    a1 inf, a2 3331657.6276684096, a3 2529460.1366856974, a4 264778.2235166051, a5 303964.7523385041, a6 329440.8366598401.
  URDF has no stiffness element: it is stated here and in a comment inside each joint (testbed:stiffness_Nm_per_rad); the spring holds stiffness (q_command - q) at the joint.
  
  Weight: gravity [0.0, 0.0, -9.81] [m/s^2] in the base frame; the calibration tool's 5.0 kg at [100.0, 0.0, 250.0] [mm] in tool0, replacing that body's mass and centre of mass (its rotational inertia kept); the weight compensator on a2, a torsion spring applying -777.8349 + -2188.62815 (q - -1.5714912483142496) [N*m] at joint value q (URDF has no spring element: apply it as a joint torque).
  
  Tracker: the link 'tracker', fixed to the root link, the tracker frame at its identified placement in the base frame (4x4, [mm]): [[ 9.9998755698741426e-01, -3.6312899748871281e-05, -4.9884418124466643e-03,  3.4840516845942293e+03], [ 0.0000000000000000e+00,  9.9997350616759684e-01, -7.2792144413490641e-03, -2.0213593677543333e+03], [ 4.9885739788895923e-03,  7.2791238659921575e-03,  9.9996106348467428e-01,  1.5027245916583352e+03], [ 0.0000000000000000e+00,  0.0000000000000000e+00,  0.0000000000000000e+00,  1.0000000000000000e+00]].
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
      <origin xyz="0.1 -7.64425884107003e-20 -0.25" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <mass value="400.0"/>
      <inertia ixx="35.0" ixy="0" ixz="0" iyy="40.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><cylinder radius="0.4" length="0.18"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.15 -6.04612623700703e-20 -0.15000000000000002" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><box size="0.6 0.52 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.25 -0.36 0.0" rpy="-1.5707963267948966 -0.0 -1.848658010105688e-18"/>
      <geometry><cylinder radius="0.13" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.21999999999999997 3.6333907160488554e-19 -0.050000000000000044" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><box size="0.24 0.2 0.32"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.385" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><box size="0.8 0.8 0.18"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05499999999999999 -9.083476790122139e-20 -0.12" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><box size="0.79 0.52 0.46"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.25 -0.36 0.0" rpy="0.0 -0.0 -1.848658010105688e-18"/>
      <geometry><box size="0.26 0.24 0.26"/></geometry>
    </collision>
  </link>
  <joint name="a1" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad inf (held rigid: compliance not identified); its value is the model's angle, not the controller's -->
    <origin xyz="0.0 0.0 0.6795180103126869" rpy="0.0 -0.0 -0.008310745845330977"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="17000.0" velocity="1.8325957145940461"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.5000000000000001 -1.303212471483362e-18 1.1102230246251565e-16" rpy="1.6892034447506092e-22 -6.0667444956474694e-21 -1.6444527782602957e-18"/>
      <mass value="220.0"/>
      <inertia ixx="3.0" ixy="0" ixz="0" iyy="30.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="5.551115123125783e-17 0.14 1.1102230246251565e-16" rpy="-1.5707963267948963 8.612947578824462e-19 -1.6443928712339348e-18"/>
      <geometry><cylinder radius="0.22" length="0.28"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.575 0.17 0.0" rpy="1.6892034447506092e-22 -6.0667444956474694e-21 -1.6444527782602957e-18"/>
      <geometry><box size="1.0 0.22 0.3"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="1.15 0.14 1.1102230246251565e-16" rpy="-1.5707963267948963 8.612947578824462e-19 -1.6443928712339348e-18"/>
      <geometry><cylinder radius="0.2" length="0.26"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.5650000000000001 0.14 1.1102230246251565e-16" rpy="1.6892034447506092e-22 -6.0667444956474694e-21 -1.6444527782602957e-18"/>
      <geometry><box size="1.57 0.28 0.44"/></geometry>
    </collision>
  </link>
  <joint name="a2" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 3331657.6276684096 N*m/rad (compliance 3.001508893636916e-07 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="0.3495709091724022 -4.728982508681519e-20 0.0" rpy="4.235165758885942e-22 0.0006949215193530002 9.02718967151898e-20"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.443460952792061" upper="-0.08726646259971647" effort="28000.0" velocity="1.7627825445142729"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.20000000000000018 -1.362903945236985e-19 -0.030000000000000027" rpy="-9.089479084365903e-23 7.694868964248963e-20 2.748292845748654e-19"/>
      <mass value="180.0"/>
      <inertia ixx="6.0" ixy="0" ixz="0" iyy="12.0" iyz="0" izz="12.0"/>
    </inertial>
    <visual>
      <origin xyz="0.050000000000000266 -0.02 0.0" rpy="-9.089479084365903e-23 7.694868964248963e-20 2.748292845748654e-19"/>
      <geometry><box size="0.44 0.36 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.4500000000000004 -6.124805202385484e-19 -0.041000000000000036" rpy="1.4598342843755815e-18 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.17" length="0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0.050000000000000266 -0.25999999999999995 0.0" rpy="-1.5707963267948966 1.8536886229094624e-19 -1.4598342843755807e-18"/>
      <geometry><cylinder radius="0.11" length="0.28"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.2599999999999998 0.07999999999999999 0.07999999999999996" rpy="1.4598342843755815e-18 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.2599999999999998 -0.08 0.07999999999999996" rpy="1.4598342843755815e-18 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.26 -1.0300131477073356e-18 -0.07999999999999996" rpy="1.4598342843755815e-18 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.07" length="0.24"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.054999999999999716 -0.02 0.0" rpy="-9.089479084365903e-23 7.694868964248963e-20 2.748292845748654e-19"/>
      <geometry><box size="0.65 0.36 0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.4500000000000004 -6.124805202385484e-19 -0.041000000000000036" rpy="-9.089479084365903e-23 7.694868964248963e-20 2.748292845748654e-19"/>
      <geometry><box size="0.4 0.34 0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.050000000000000266 -0.25999999999999995 0.0" rpy="-9.089479084365903e-23 7.694868964248963e-20 2.748292845748654e-19"/>
      <geometry><box size="0.22 0.28 0.22"/></geometry>
    </collision>
  </link>
  <joint name="a3" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 2529460.1366856974 N*m/rad (compliance 3.9534127677943195e-07 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="1.1503460799583327 -7.474725312494818e-19 1.1102230246251565e-16" rpy="-2.54596032618498e-22 0.00021212124289874857 -1.4598957607828162e-18"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0943951023931953" upper="2.705260340591211" effort="13000.0" velocity="1.8675022996339325"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="-0.34999999999999964 -6.505213034913027e-19 1.1102230246251565e-16" rpy="-3.924227396590208e-20 2.69998110284208e-20 -8.22503602929822e-20"/>
      <mass value="80.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="4.0" iyz="0" izz="4.0"/>
    </inertial>
    <visual>
      <origin xyz="-0.46999999999999975 -1.3010426069826053e-18 0.0" rpy="1.954662424482675e-18 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.14" length="0.56"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.10000000000000009 0.12999999999999998 1.1102230246251565e-16" rpy="-3.924227396590208e-20 2.69998110284208e-20 -8.22503602929822e-20"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="-0.0999999999999992 -0.13 0.0" rpy="-3.924227396590208e-20 2.69998110284208e-20 -8.22503602929822e-20"/>
      <geometry><box size="0.2 0.06 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.46999999999999975 -1.3010426069826053e-18 0.0" rpy="-3.924227396590208e-20 2.69998110284208e-20 -8.22503602929822e-20"/>
      <geometry><box size="0.56 0.28 0.28"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.09999999999999964 2.3852447794681098e-18 0.0" rpy="-3.924227396590208e-20 2.69998110284208e-20 -8.22503602929822e-20"/>
      <geometry><box size="0.2 0.32 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a4" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 264778.2235166051 N*m/rad (compliance 3.776745635342201e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="1.200418525716743 -1.6600417466150037e-18 -0.04096984968299222" rpy="-0.0008546942262050748 7.694868964248963e-20 2.748292845748654e-19"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="2800.0" velocity="2.129301687433082"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.06000000000000005 -6.505213034913027e-19 1.1102230246251565e-16" rpy="-7.08578562020013e-20 2.281939862198974e-20 -9.412355433428331e-19"/>
      <mass value="30.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <origin xyz="-4.440892098500626e-16 -6.505213034913027e-19 0.0" rpy="-1.5707963267948963 6.733404198539111e-19 7.940902621818244e-19"/>
      <geometry><cylinder radius="0.1" length="0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.10000000000000009 -5.421010862427522e-19 0.0" rpy="-7.08578562020013e-20 2.281939862198974e-20 -9.412355433428331e-19"/>
      <geometry><box size="0.16 0.16 0.16"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.03999999999999959 -6.505213034913027e-19 0.0" rpy="-7.08578562020013e-20 2.281939862198974e-20 -9.412355433428331e-19"/>
      <geometry><box size="0.28 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="a5" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 303964.7523385041 N*m/rad (compliance 3.28985513059215e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="4.440892098500626e-16 -5.421010862427522e-19 1.1102230246251565e-16" rpy="-3.9242197838493e-20 -0.0006414504306261866 -3.598506336448333e-18"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.138028333693054" upper="2.138028333693054" effort="2800.0" velocity="1.9722220547535925"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0.21499999999999986 -8.673617379884035e-19 0.0" rpy="-2.3081211755665672e-20 9.03376552438975e-21 -6.670453446547929e-19"/>
      <mass value="8.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <origin xyz="0.21499999999999986 -8.673617379884035e-19 0.0" rpy="8.294042407764613e-19 1.5707963267948963 0.0"/>
      <geometry><cylinder radius="0.09" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.21499999999999986 -8.673617379884035e-19 0.0" rpy="-2.3081211755665672e-20 9.03376552438975e-21 -6.670453446547929e-19"/>
      <geometry><box size="0.05 0.18 0.18"/></geometry>
    </collision>
  </link>
  <joint name="a6" type="revolute">
    <!-- testbed:stiffness_Nm_per_rad 329440.8366598401 N*m/rad (compliance 3.03544639498514e-06 rad/(N*m)); its value is the model's angle, not the controller's -->
    <origin xyz="-4.440892098500626e-16 -6.505213034913027e-19 0.0" rpy="-0.008141874290175795 2.2819376909729637e-20 7.935342656761164e-19"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1.0 0.0 0.0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="540.0" velocity="3.0543261909900767"/>
  </joint>
  <link name="tool0">
    <inertial>
      <origin xyz="0.09999999999999987 2.6020852139652106e-18 0.25" rpy="1.3484523100603449e-18 -2.799554007471056e-20 -3.001964566678916e-20"/>
      <mass value="5.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0.0 1.734723475976807e-18 0.009999999999999787" rpy="1.3484523100603449e-18 -2.799554007471056e-20 -3.001964566678916e-20"/>
      <geometry><cylinder radius="0.06" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-1.1102230246251565e-16 2.6020852139652106e-18 0.11000000000000032" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><cylinder radius="0.018" length="0.18000000000000002"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-1.110713083803531e-16 1.3528984092669043e-17 0.20000000000000034" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-1.1097329654467822e-16 -8.324813664738622e-18 0.02000000000000031" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.04999999999999993 0.0 0.2149999999999994" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><cylinder radius="0.018" length="0.1044030650891055"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.09999999999999995 2.1149974815187475e-19 0.22999999999999943" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-7.632783294297951e-17 -2.1149974815187475e-19 0.1999999999999994" rpy="-3.141592653589793 -1.2793395323170296 -3.141592653589793"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.0 1.734723475976807e-18 0.009999999999999787" rpy="1.3484523100603449e-18 -2.799554007471056e-20 -3.001964566678916e-20"/>
      <geometry><box size="0.12 0.12 0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="-1.1102230246251565e-16 2.6020852139652106e-18 0.11000000000000032" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><cylinder radius="0.02" length="0.18000000000000002"/></geometry>
    </collision>
    <collision>
      <origin xyz="-1.110713083803531e-16 1.3528984092669043e-17 0.20000000000000034" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="-1.1097329654467822e-16 -8.324813664738622e-18 0.02000000000000031" rpy="3.141592653589793 -5.700966263174628e-19 -3.001964566678916e-20"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04999999999999993 8.673617379884035e-19 0.21999999999999975" rpy="-3.141592653589793 -1.190289949682532 3.141592653589793"/>
      <geometry><cylinder radius="0.03" length="0.10770329614269009"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.09999999999999995 1.0266450287016725e-18 0.23999999999999974" rpy="-3.141592653589793 -1.190289949682532 3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="-9.020562075079397e-17 7.080784472751346e-19 0.19999999999999976" rpy="-3.141592653589793 -1.190289949682532 3.141592653589793"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="tool0_fixed" type="fixed">
    <origin xyz="0.24140130435403062 -8.673617379884035e-19 -1.1102230246251565e-16" rpy="8.294042407764613e-19 1.5707963267948963 0.0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
  <link name="attachment_site"/>
  <joint name="attachment_site_site" type="fixed">
    <origin xyz="0.0 1.734723475976807e-18 -4.440892098500626e-16" rpy="1.3484523100603449e-18 -2.799554007471056e-20 -3.001964566678916e-20"/>
    <parent link="tool0"/>
    <child link="attachment_site"/>
  </joint>
  <link name="smr"/>
  <joint name="smr_site" type="fixed">
    <origin xyz="0.09928292485176304 1.734723475976807e-18 0.25000000000000044" rpy="1.3484523100603449e-18 -2.799554007471056e-20 -3.001964566678916e-20"/>
    <parent link="tool0"/>
    <child link="smr"/>
  </joint>
  <link name="tracker"/>
  <joint name="tracker_placement" type="fixed">
    <origin xyz="3.4840516845942293 -2.021359367754333 1.5027245916583352" rpy="0.007279278726792811 -0.004988594669955511 0.0"/>
    <parent link="world"/>
    <child link="tracker"/>
  </joint>
</robot>
