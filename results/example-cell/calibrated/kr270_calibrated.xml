<mujoco model="kuka_kr270 calibrated">
  <!--
  The calibrated kr270.xml (SHA-256 337ef4c2c1b4bd2810a22aaabec6e50e84d79ee230c1af935f724282427e04e7) as identified in scenario 'cell' (22 parameters), written by the testbed's export-model command. Lengths in [m], angles in [rad].
  
  JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S: at joint values q this file puts the targets where the identified model puts them at model angles q (identified.csv's plans and measurements hold the controller's angles q_c; this robot's controller shows the model's angles, q = q_c).
  
  Applied: the identified placements of the bodies link_1, link_2, link_3, link_4, link_5, link_6, tool0; the zero offsets of a1, a2, a3, a4, a5, a6, baked into their links (each turned by its offset about its joint's axis through the anchor, or moved along a slide's axis); the identified positions of the target sites smr.
  Held at nominal, merged into identified parameters: base.z_mm into d1, base.rot_z_rad into theta1, smr.y_mm into theta6, smr.z_mm into d6.
  
  Joint stiffness [N*m/rad] ([N/m] for a slide), 1/k of the identified compliance k; inf: held rigid (its compliance not identified):
    a1 inf, a2 3331657.6276684096, a3 2529460.1366856974, a4 264778.2235166051, a5 303964.7523385041, a6 329440.8366598401.
  Here the gain kp of each joint's position actuator (ctrl: the commanded model angle; the actuator holds kp (ctrl - q)) and testbed:stiffness_Nm_per_rad; a rigid joint's actuator keeps the original file's gain, a servo.
  
  Weight: gravity [0.0, 0.0, -9.81] [m/s^2] in the base frame; the calibration tool's 5.0 kg at [100.0, 0.0, 250.0] [mm] in tool0, replacing that body's mass and centre of mass (its rotational inertia kept); the weight compensator on a2, a torsion spring applying -777.8349 + -2188.62815 (q - -1.5714912483142496) [N*m] at joint value q (the joint's stiffness and springref).
  
  Tracker: the body 'tracker' of the scene file beside this one, the tracker frame at its identified placement in the base frame (4x4, [mm]): [[ 9.9998755698741426e-01, -3.6312899748871281e-05, -4.9884418124466643e-03,  3.4840516845942293e+03], [ 0.0000000000000000e+00,  9.9997350616759684e-01, -7.2792144413490641e-03, -2.0213593677543333e+03], [ 4.9885739788895923e-03,  7.2791238659921575e-03,  9.9996106348467428e-01,  1.5027245916583352e+03], [ 0.0000000000000000e+00,  0.0000000000000000e+00,  0.0000000000000000e+00,  1.0000000000000000e+00]].
-->
  <!--
    KUKA KR 270 R2700 ultra, kinematics from docs/robot.md (see README.md here).
    Every arm length and every joint zero offset is one attribute:
      d1 = link_1 pos z, a1 = link_2 pos x, a2 = link_3 pos x, a3 = link_4 pos z (-0.041),
      d4 = link_4 pos x, d6 = tool0 pos x; the zero offset of joint aN is that joint's `ref`
      (the true angle is the commanded one minus ref, so ref = -dtheta).
    Angles in radians: each is the double np.deg2rad gives for the degrees of docs/robot.md.
    The position actuators actuator1 ... actuator6 on joints a1 ... a6 are the virtual-joint
    springs: kp = 1 / compliance. Their force ranges, the masses and the inertias are estimates
    (README.md). Collision geoms (class collision, group 3) enclose the visual ones.
  -->
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.001" integrator="implicitfast" gravity="0.0 0.0 -9.81" />

  <default>
    <default class="kr270">
      <joint damping="2000" armature="5" />
      <position inheritrange="1" />
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="orange" />
        <default class="visual_dark">
          <geom material="dark" />
        </default>
      </default>
      <default class="collision">
        <geom type="box" contype="1" conaffinity="1" group="3" />
      </default>
      <default class="a1">
        <joint axis="0 0 -1" range="-3.2288591161895095 3.2288591161895095" armature="40" damping="90000" />
        <position kp="3333333.3333333335" forcerange="-17000 17000" />
      </default>
      <default class="a2">
        <joint axis="0 1 0" range="-2.443460952792061 -0.08726646259971647" armature="40" damping="60000" />
        <position kp="3333333.3333333335" forcerange="-28000 28000" />
      </default>
      <default class="a3">
        <joint axis="0 1 0" range="-2.0943951023931953 2.705260340591211" armature="30" damping="30000" />
        <position kp="2500000.0" forcerange="-13000 13000" />
      </default>
      <default class="a4">
        <joint axis="-1 0 0" range="-6.1086523819801535 6.1086523819801535" armature="5" damping="2500" />
        <position kp="263157.89473684214" forcerange="-2800 2800" />
      </default>
      <default class="a5">
        <joint axis="0 1 0" range="-2.138028333693054 2.138028333693054" armature="5" damping="2500" />
        <position kp="303030.30303030304" forcerange="-2800 2800" />
      </default>
      <default class="a6">
        <joint axis="-1 0 0" range="-6.1086523819801535 6.1086523819801535" armature="3" damping="1600" />
        <position kp="212765.95744680852" forcerange="-540 540" />
      </default>
    </default>
  </default>

  <asset>
    <material name="orange" rgba="0.96 0.45 0.05 1" />
    <material name="dark" rgba="0.15 0.15 0.17 1" />
    <material name="smr" rgba="0.85 0.85 0.9 1" specular="1" shininess="1" />
  </asset>

  <worldbody>
    <body name="base_link" childclass="kr270">
      <inertial pos="0 0 0.1" mass="300" diaginertia="20 20 30" />
      <geom class="visual_dark" type="box" size="0.5 0.5 0.02" pos="0 0 0.02" />
      <geom class="visual_dark" type="cylinder" size="0.42 0.1" pos="0 0 0.1" />
      <geom class="collision" size="0.5 0.5 0.1" pos="0 0 0.1" />
      <body name="link_1" pos="0.0 0.0 0.6795180103126869" quat="0.9999913664503598 0.0 0.0 -0.004155360964119138">
        <inertial pos="0.1 0 -0.25" mass="400" diaginertia="35 40 30" />
        <joint name="a1" class="a1" />
        <geom class="visual" type="cylinder" size="0.4 0.09" pos="0 0 -0.385" />
        <geom class="visual" type="box" size="0.3 0.26 0.2" pos="0.15 0 -0.15" />
        <geom class="visual_dark" type="cylinder" size="0.13 0.12" pos="0.25 -0.36 0" zaxis="0 1 0" />
        <geom class="visual" type="box" size="0.12 0.1 0.16" pos="-0.22 0 -0.05" />
        <geom class="collision" size="0.4 0.4 0.09" pos="0 0 -0.385" />
        <geom class="collision" size="0.395 0.26 0.23" pos="0.055 0 -0.12" />
        <geom class="collision" size="0.13 0.12 0.13" pos="0.25 -0.36 0" />
        <body name="link_2" pos="0.3495709091724022 0.0 0.0" quat="0.9999999396355108 0.0 0.00034746075268506956 0.0">
          <inertial pos="0.5 0 0" mass="220" diaginertia="3 30 30" />
          <joint name="a2" class="a2" stiffness="2188.62815" springref="-1.9268896288020452" />
          <geom class="visual" type="cylinder" size="0.22 0.14" pos="0 0.14 0" zaxis="0 1 0" />
          <geom class="visual" type="box" size="0.5 0.11 0.15" pos="0.575 0.17 0" />
          <geom class="visual" type="cylinder" size="0.2 0.13" pos="1.15 0.14 0" zaxis="0 1 0" />
          <geom class="collision" size="0.785 0.14 0.22" pos="0.565 0.14 0" />
          <body name="link_3" pos="1.1503460799583325 0.0 0.0" quat="0.9999999943755723 0.0 0.0001060606212505309 0.0">
            <inertial pos="0.2 0 -0.03" mass="180" diaginertia="6 12 12" />
            <joint name="a3" class="a3" />
            <geom class="visual" type="box" size="0.22 0.18 0.2" pos="0.05 -0.02 0" />
            <geom class="visual" type="cylinder" size="0.17 0.2" pos="0.45 0 -0.041" zaxis="1 0 0" />
            <geom class="visual_dark" type="cylinder" size="0.11 0.14" pos="0.05 -0.26 0" zaxis="0 1 0" />
            <geom class="visual_dark" type="cylinder" size="0.07 0.12" pos="-0.26 0.08 0.08" zaxis="1 0 0" />
            <geom class="visual_dark" type="cylinder" size="0.07 0.12" pos="-0.26 -0.08 0.08" zaxis="1 0 0" />
            <geom class="visual_dark" type="cylinder" size="0.07 0.12" pos="-0.26 0 -0.08" zaxis="1 0 0" />
            <geom class="collision" size="0.325 0.18 0.2" pos="-0.055 -0.02 0" />
            <geom class="collision" size="0.2 0.17 0.17" pos="0.45 0 -0.041" />
            <geom class="collision" size="0.11 0.14 0.11" pos="0.05 -0.26 0" />
            <body name="link_4" pos="1.2004185257167428 0.0 -0.040969849682992145" quat="0.9999999086872239 -0.00042734710009512025 0.0 0.0">
              <inertial pos="-0.35 0 0" mass="80" diaginertia="1 4 4" />
              <joint name="a4" class="a4" />
              <geom class="visual" type="cylinder" size="0.14 0.28" pos="-0.47 0 0" zaxis="1 0 0" />
              <geom class="visual" type="box" size="0.1 0.03 0.1" pos="-0.1 0.13 0" />
              <geom class="visual" type="box" size="0.1 0.03 0.1" pos="-0.1 -0.13 0" />
              <geom class="collision" size="0.28 0.14 0.14" pos="-0.47 0 0" />
              <geom class="collision" size="0.1 0.16 0.1" pos="-0.1 0 0" />
              <body name="link_5" pos="0.0 0.0 0.0" quat="0.9999999485676686 0.0 -0.0003207252098145447 0.0">
                <inertial pos="0.06 0 0" mass="30" diaginertia="0.3 0.3 0.3" />
                <joint name="a5" class="a5" />
                <geom class="visual_dark" type="cylinder" size="0.1 0.1" zaxis="0 1 0" />
                <geom class="visual" type="box" size="0.08 0.08 0.08" pos="0.1 0 0" />
                <geom class="collision" size="0.14 0.1 0.1" pos="0.04 0 0" />
                <body name="link_6" pos="0.0 0.0 0.0" quat="0.999991713746824 -0.004070925900809737 0.0 0.0">
                  <inertial pos="0.215 0 0" mass="8" diaginertia="0.06 0.04 0.04" />
                  <joint name="a6" class="a6" />
                  <geom class="visual_dark" type="cylinder" size="0.09 0.025" pos="0.215 0 0" zaxis="1 0 0" />
                  <geom class="collision" size="0.025 0.09 0.09" pos="0.215 0 0" />
                  <!-- The calibration tool is bolted to the flange, so its geoms and the SMR site live
                       in tool0 itself: pinocchio 4.1's MJCF parser misplaces sites of a jointless body
                       nested in another jointless body (stack-of-tasks/pinocchio#2934). -->
                  <body name="tool0" pos="0.24140130435403054 0.0 0.0" euler="0 1.5707963267948966 0">
                    <inertial pos="0.1 0.0 0.25" mass="5.0" diaginertia="0.03 0.03 0.006" />
                    <site name="attachment_site" size="0.01" rgba="1 0 0 1" group="4" />
                    <geom class="visual_dark" type="cylinder" size="0.06 0.01" pos="0 0 0.01" />
                    <geom class="visual_dark" type="capsule" size="0.018" fromto="0 0 0.02 0 0 0.2" />
                    <geom class="visual_dark" type="capsule" size="0.018" fromto="0 0 0.2 0.1 0 0.23" />
                    <site name="smr" pos="0.09928292485176307 0.0 0.25" size="0.0191" material="smr" group="2" />
                    <geom class="collision" size="0.06 0.06 0.01" pos="0 0 0.01" />
                    <geom class="collision" type="capsule" size="0.02" fromto="0 0 0.02 0 0 0.2" />
                    <geom class="collision" type="capsule" size="0.03" fromto="0 0 0.2 0.1 0 0.24" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="base_link" body2="link_1" />
  </contact>

  <actuator>
    <position name="actuator1" joint="a1" class="a1" />
    <position name="actuator2" joint="a2" class="a2" kp="3331657.6276684096" />
    <position name="actuator3" joint="a3" class="a3" kp="2529460.1366856974" />
    <position name="actuator4" joint="a4" class="a4" kp="264778.2235166051" />
    <position name="actuator5" joint="a5" class="a5" kp="303964.7523385041" />
    <position name="actuator6" joint="a6" class="a6" kp="329440.8366598401" />
  </actuator>

  <custom>
    <!-- The testbed's names for this robot's parameters (docs/robot.md, Wu et al. 2013): each is an
         alias of a generic name derived from the tree (testbed/robot/parameter_space.py), and the
         named sets are those of the paper's scenarios. -->
    <text name="testbed:aliases" data="d1=j1.z_mm a1=j2.x_mm a2=j3.x_mm a3=j4.z_mm d4=j4.x_mm d6=tool.x_mm       theta1=j1.offset_rad theta2=j2.offset_rad theta3=j3.offset_rad theta4=j4.offset_rad theta5=j5.offset_rad theta6=j6.offset_rad       k1=j1.k k2=j2.k k3=j3.k k4=j4.k k5=j5.k k6=j6.k" />
    <text name="testbed:sets" data="paper9 = a1 a2 a3 d4 theta2 theta3 theta4 theta5 theta6;       geometric12 = d1 a1 a2 a3 d4 d6 theta1 theta2 theta3 theta4 theta5 theta6;       elastostatic5 = k2 k3 k4 k5 k6; elastostatic6 = k1 k2 k3 k4 k5 k6" />
    <!-- The rated payload's weight, about 270 kg (README): the largest load of the testbed's
         scenarios (docs/scenarios.md). -->
    <text name="testbed:rated_force_N" data="2650" />
    <!-- The joint stiffness of the calibrated robot: the identified one (the header says how it is held). -->
    <numeric name="testbed:stiffness_Nm_per_rad" data="inf 3331657.6276684096 2529460.1366856974 264778.2235166051 303964.7523385041 329440.8366598401" />
    <!-- The A2 weight compensator, an assumption (docs/cell.md, "Weight compensator";
         testbed/robot/compensator.py): tau_c = tau_ref + c (phi - phi_ref) on joint 2 (A2),
         phi_ref = -90 deg, tau_ref = -777.8349 N*m, c = -2188.62815 N*m/rad, sized to balance a
         share 0.5 of the arm's gravity torque about A2 at home (g2 = -1555.6698 N*m,
         dg2/dq2 = -4377.2563 N*m/rad with this file's masses). -->
    <!-- Calibrated: the law of identified.csv on this file's joint coordinate, its reference lowered by the joint's identified zero offset (baked into the link). -->
    <numeric name="testbed:compensator" data="2 -1.5714912483142496 -777.8349 -2188.62815 0.5" />
    <!-- Each axis's maximum speed, in the controller's angles and in chain order, [deg/s]:
         the README's "Joint limits and speeds" (KUKA datasheet V46.1), A1 … A6. The export-program command times the PTP moves between poses by them. -->
    <numeric name="testbed:joint_speed_deg_s" data="105 101 107 122 113 175" />
    <!-- Who makes the arm and the language its controller is programmed in: export-program
         writes KRL only for a KUKA controller that runs KRL (docs/robot.md). -->
    <text name="testbed:maker" data="KUKA" />
    <text name="testbed:robot_language" data="KRL" />
  </custom>

  <keyframe>
    <key name="home" qpos="0 -1.5707963267948966 1.5707963267948966 0 0 0" ctrl="0 -1.5707963267948966 1.5707963267948966 0 0 0" />
  </keyframe>
</mujoco>
