<mujoco model="fanuc_r2000ic_165f">
  <!--
    FANUC R-2000iC/165F, kinematics of the ROS-Industrial and FANUC URDFs (see README.md here).
    Every arm length is one attribute, all frames parallel to the base at q = 0 (x forward, z up):
      base height 670 mm = link_1 pos z, J1-J2 offset 312 mm = link_2 pos x, upper arm 1075 mm =
      link_3 pos z, J3 offset 225 mm = link_4 pos z, forearm 1280 mm = link_5 pos x, flange
      215 mm = tool0 pos x; joint axes as in the URDFs.
    The joint angles are the model's (the URDFs'): joint_3 is the angle between the upper arm and
    the forearm. FANUC's controller shows J3 measured from the horizontal: model joint_3 =
    controller J3 + controller J2 (J23_factor = 1, README.md); every other joint is the same.
    Angles in radians: each is the double np.deg2rad gives for the degrees of README.md.
    Masses, centres of mass and inertias are FANUC's (its URDF). The position actuators
    actuator1 ... actuator6 on joint_1 ... joint_6 are the virtual-joint springs: kp = 1 /
    compliance, the joint stiffness; these compliances are the KR 270's scaled by rated moment,
    an estimate (README.md). Force ranges are FANUC's URDF effort limits. Collision geoms (class
    collision, group 3) enclose the visual ones.
  -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <default class="r2000ic">
      <joint damping="2000" armature="5"/>
      <position inheritrange="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="yellow"/>
        <default class="visual_dark">
          <geom material="dark"/>
        </default>
      </default>
      <default class="collision">
        <geom type="box" contype="1" conaffinity="1" group="3"/>
      </default>
      <default class="joint_1">
        <joint axis="0 0 1" range="-3.2288591161895095 3.2288591161895095" armature="40" damping="47000"/>
        <position kp="2000000.0" forcerange="-10000 10000"/>
      </default>
      <default class="joint_2">
        <joint axis="0 1 0" range="-1.0471975511965976 1.3264502315156905" armature="40" damping="66000"/>
        <position kp="2000000.0" forcerange="-20000 20000"/>
      </default>
      <default class="joint_3">
        <joint axis="0 -1 0" range="-1.3788101090755203 3.141592653589793" armature="30" damping="27000"/>
        <position kp="1492537.3134328357" forcerange="-20000 20000"/>
      </default>
      <default class="joint_4">
        <joint axis="-1 0 0" range="-6.283185307179586 6.283185307179586" armature="5" damping="1640"/>
        <position kp="158730.15873015873" forcerange="-4000 4000"/>
      </default>
      <default class="joint_5">
        <joint axis="0 -1 0" range="-2.181661564992912 2.181661564992912" armature="5" damping="1830"/>
        <position kp="181818.18181818182" forcerange="-4000 4000"/>
      </default>
      <default class="joint_6">
        <joint axis="-1 0 0" range="-6.283185307179586 6.283185307179586" armature="3" damping="1120"/>
        <position kp="128205.1282051282" forcerange="-3000 3000"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="yellow" rgba="0.98 0.82 0.05 1"/>
    <material name="dark" rgba="0.15 0.15 0.17 1"/>
    <material name="smr" rgba="0.85 0.85 0.9 1" specular="1" shininess="1"/>
  </asset>

  <worldbody>
    <body name="base_link" childclass="r2000ic">
      <inertial pos="-0.104 -0.00417 0.135" mass="201"
        fullinertia="6.34 12.3 15.7 0.076 -0.138 0.00678"/>
      <geom class="visual_dark" type="box" size="0.45 0.45 0.025" pos="0 0 0.025"/>
      <geom class="visual_dark" type="cylinder" size="0.36 0.1" pos="0 0 0.15"/>
      <geom class="collision" size="0.45 0.45 0.125" pos="0 0 0.125"/>
      <body name="link_1" pos="0 0 0.67">
        <inertial pos="0.0206 0.0683 -0.123" mass="381"
          fullinertia="19.7 27.5 32.1 3.79 -1.49 -0.516"/>
        <joint name="joint_1" class="joint_1"/>
        <geom class="visual" type="cylinder" size="0.38 0.08" pos="0 0 -0.34"/>
        <geom class="visual" type="box" size="0.28 0.25 0.2" pos="0.12 0 -0.1"/>
        <geom class="visual_dark" type="cylinder" size="0.13 0.12" pos="0.312 -0.38 0" zaxis="0 1 0"/>
        <geom class="collision" size="0.38 0.38 0.08" pos="0 0 -0.34"/>
        <geom class="collision" size="0.28 0.25 0.2" pos="0.12 0 -0.1"/>
        <geom class="collision" size="0.13 0.12 0.13" pos="0.312 -0.38 0"/>
        <body name="link_2" pos="0.312 0 0">
          <inertial pos="-0.00183 0.229 0.441" mass="211"
            fullinertia="27.6 28.4 4.04 0.107 -0.763 -2.1"/>
          <joint name="joint_2" class="joint_2"/>
          <geom class="visual" type="cylinder" size="0.22 0.13" pos="0 0.13 0" zaxis="0 1 0"/>
          <geom class="visual" type="box" size="0.15 0.11 0.46" pos="0 0.16 0.5375"/>
          <geom class="visual" type="cylinder" size="0.2 0.13" pos="0 0.13 1.075" zaxis="0 1 0"/>
          <geom class="collision" type="capsule" size="0.22" fromto="0 0 0 0 0.26 0"/>
          <geom class="collision" size="0.15 0.11 0.46" pos="0 0.16 0.5375"/>
          <geom class="collision" type="capsule" size="0.2" fromto="0 0 1.075 0 0.26 1.075"/>
          <body name="link_3" pos="0 0 1.075">
            <inertial pos="0.324 0.055 0.127" mass="267"
              fullinertia="8.35 26 26.4 1.22 -3.34 0.436"/>
            <joint name="joint_3" class="joint_3"/>
            <geom class="visual" type="box" size="0.3 0.17 0.22" pos="-0.05 -0.03 0.13"/>
            <geom class="visual_dark" type="cylinder" size="0.06 0.1" pos="-0.42 0.07 0.28" zaxis="1 0 0"/>
            <geom class="visual_dark" type="cylinder" size="0.06 0.1" pos="-0.42 -0.07 0.28" zaxis="1 0 0"/>
            <geom class="collision" size="0.3 0.17 0.22" pos="-0.05 -0.03 0.13"/>
            <geom class="collision" size="0.1 0.13 0.06" pos="-0.42 0 0.28"/>
            <body name="link_4" pos="0 0 0.225">
              <inertial pos="1.18 -0.00867 0" mass="10.5"
                fullinertia="0.0412 0.0947 0.0925 0.00554 0 0"/>
              <joint name="joint_4" class="joint_4"/>
              <geom class="visual" type="cylinder" size="0.13 0.4" pos="0.65 0 0" zaxis="1 0 0"/>
              <geom class="visual" type="box" size="0.1 0.025 0.09" pos="1.16 0.125 0"/>
              <geom class="visual" type="box" size="0.1 0.025 0.09" pos="1.16 -0.125 0"/>
              <geom class="collision" size="0.4 0.13 0.13" pos="0.65 0 0"/>
              <geom class="collision" size="0.1 0.15 0.09" pos="1.16 0 0"/>
              <body name="link_5" pos="1.28 0 0">
                <inertial pos="0.0485 -0.0214 0" mass="19.1"
                  fullinertia="0.142 0.169 0.209 -0.0218 0 0"/>
                <joint name="joint_5" class="joint_5"/>
                <geom class="visual_dark" type="cylinder" size="0.09 0.1" zaxis="0 1 0"/>
                <geom class="visual" type="box" size="0.07 0.07 0.07" pos="0.1 0 0"/>
                <geom class="collision" size="0.13 0.1 0.09" pos="0.04 0 0"/>
                <body name="link_6" pos="0 0 0">
                  <inertial pos="0.198 0 0.0000957" mass="0.982"
                    fullinertia="0.00275 0.00148 0.00148 0 -0.000000701 0"/>
                  <joint name="joint_6" class="joint_6"/>
                  <geom class="visual_dark" type="cylinder" size="0.08 0.02" pos="0.195 0 0" zaxis="1 0 0"/>
                  <geom class="collision" size="0.02 0.08 0.08" pos="0.195 0 0"/>
                  <!-- The flange frame: ROS-Industrial's tool0 (x up, z out of the flange at
                       q = 0). The calibration tool is bolted to it, so its geoms and the SMR site
                       live in tool0 itself: pinocchio 4.1's MJCF parser misplaces sites of a
                       jointless body nested in another jointless body
                       (stack-of-tasks/pinocchio#2934). -->
                  <body name="tool0" pos="0.215 0 0" quat="0 0.7071067811865476 0 0.7071067811865476">
                    <inertial pos="0.04 0 0.12" mass="3.5" diaginertia="0.03 0.03 0.006"/>
                    <site name="attachment_site" size="0.01" rgba="1 0 0 1" group="4"/>
                    <geom class="visual_dark" type="cylinder" size="0.06 0.01" pos="0 0 0.01"/>
                    <geom class="visual_dark" type="capsule" size="0.018" fromto="0 0 0.02 0 0 0.2"/>
                    <geom class="visual_dark" type="capsule" size="0.018" fromto="0 0 0.2 0.1 0 0.23"/>
                    <site name="smr" pos="0.1 0 0.25" size="0.0191" material="smr" group="2"/><site name="smr_b" pos="-0.08 0.06 0.22" size="0.0191" material="smr" group="2"/><site name="smr_c" pos="0.02 -0.1 0.18" size="0.0191" material="smr" group="2"/>
                    <geom class="collision" size="0.06 0.06 0.01" pos="0 0 0.01"/>
                    <geom class="collision" type="capsule" size="0.02" fromto="0 0 0.02 0 0 0.2"/>
                    <geom class="collision" type="capsule" size="0.03" fromto="0 0 0.2 0.1 0 0.24"/>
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
    <exclude body1="base_link" body2="link_1"/>
  </contact>

  <actuator>
    <position name="actuator1" joint="joint_1" class="joint_1"/>
    <position name="actuator2" joint="joint_2" class="joint_2"/>
    <position name="actuator3" joint="joint_3" class="joint_3"/>
    <position name="actuator4" joint="joint_4" class="joint_4"/>
    <position name="actuator5" joint="joint_5" class="joint_5"/>
    <position name="actuator6" joint="joint_6" class="joint_6"/>
  </actuator>

  <custom>
    <!-- The rated payload's weight, 165 kg × 9.81 m/s² = 1618.65 N rounded to three digits as the
         KR 270's 2650 N (README): the largest load of the testbed's scenarios on this robot
         (docs/scenarios.md, "Any robot"). -->
    <text name="testbed:rated_force_N" data="1620"/>
    <!-- The joint stiffness is the position actuators' kp, the virtual-joint springs
         (kp = 1 / compliance): the KR 270's compliances scaled by rated moment, an estimate
         (README, "Joint compliance"). -->
    <text name="testbed:kp_is_stiffness" data="true"/>
    <!-- The J2 balancer, an assumption (README, "J2 balancer"): the KR 270's rule, tau_c = tau_ref
         + c (phi - phi_ref) on joint 2 (J2), phi_ref = 0 (home), tau_ref = -642.5065 N*m,
         c = -2248.60745 N*m/rad, sized to balance a share 0.5 of the arm's gravity torque about J2
         at home (g2 = -1285.0130 N*m, dg2/dq2 = -4497.2149 N*m/rad with this file's masses). -->
    <numeric name="testbed:compensator" data="2 0 -642.5065 -2248.60745 0.5"/>
    <!-- The controller's angles (README, "Controller angles"): FANUC's J3 is measured from the
         horizontal, the model's joint_3 from the upper arm: theta3 = J3 + J2 (ROS-Industrial's
         J23_factor = 1), every other joint the same. C row by row, q_model = C q_controller + o;
         no offsets. Plans, measurements and programs carry the controller's angles. -->
    <numeric name="testbed:controller_coupling" data="1 0 0 0 0 0  0 1 0 0 0 0  0 1 1 0 0 0  0 0 0 1 0 0  0 0 0 0 1 0  0 0 0 0 0 1"/>
    <numeric name="testbed:controller_offset_deg" data="0 0 0 0 0 0"/>
    <!-- The controller's J3 range, -132 ... +180 deg (the operator's manual's figures, as the
         ROS-Industrial URDF gives them; README, "Joint limits"): a limit on theta3 - theta2. The
         other joints' ranges are the joint ranges above, in the model's angles, which are the
         controller's for them (-inf inf: no further limit). -->
    <numeric name="testbed:controller_range_deg" data="-inf inf  -inf inf  -132 180  -inf inf  -inf inf  -inf inf"/>
    <!-- Each axis's maximum speed, in the controller's angles and in chain order, [deg/s]:
         the README's "Joint limits and speeds" (FANUC's URDF, the operator's manual's figures), J1 … J6 of the controller: J3's speed is the controller's J3, measured from the horizontal. The export-program command times the PTP moves between poses by them. -->
    <numeric name="testbed:joint_speed_deg_s" data="130 115 125 180 180 260"/>
    <!-- Who makes the arm and the language its controller is programmed in: export-program
         writes KRL only for a KUKA controller that runs KRL (docs/robot.md). -->
    <text name="testbed:maker" data="FANUC"/>
    <text name="testbed:robot_language" data="TP"/>
  </custom>

  <keyframe>
    <key name="home" qpos="0 0 0 0 0 0" ctrl="0 0 0 0 0 0"/>
    <key name="test" qpos="0 0.3490658503988659 -0.17453292519943295 0 -1.0471975511965976 0"
      ctrl="0 0.3490658503988659 -0.17453292519943295 0 -1.0471975511965976 0"/>
  </keyframe>
</mujoco>
