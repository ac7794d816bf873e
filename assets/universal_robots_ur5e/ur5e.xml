<mujoco model="universal_robots_ur5e">
  <!--
    Universal Robots UR5e, built from UR's published DH table (README.md): each body sits at the DH
    transform of the joint before it, Tz(d) Tx(a) Rx(alpha), so every d and a is one attribute:
      d1 = upper_arm_link pos z, a2 = forearm_link pos x, a3 = wrist_1_link pos x,
      d4 = wrist_2_link pos z, d5 = wrist_3_link pos z, d6 = tool0 pos z;
    every joint turns about its body's z axis (the DH z of the joint). Angles in radians.
    The position actuators actuator1 ... actuator6 are the virtual-joint springs: kp = 1 / compliance
    (an assumption, README.md). Link masses and centres of mass are UR's; inertias are estimates.
  -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <default class="ur5e">
      <!-- forcerange documents UR's joint torque limits; forcelimited="false" because the static
           solve of the elastostatic scenarios must never be clipped (README.md). -->
      <position inheritrange="1" forcelimited="false"/>
      <default class="size3">
        <joint range="-6.283185307179586 6.283185307179586" armature="0.5" damping="300"/>
        <position kp="33333.333333333336" forcerange="-150 150"/>
      </default>
      <default class="size1">
        <joint range="-6.283185307179586 6.283185307179586" armature="0.1" damping="60"/>
        <position kp="10000.0" forcerange="-28 28"/>
      </default>
      <default class="visual">
        <geom type="cylinder" contype="0" conaffinity="0" group="2" material="light"/>
        <default class="visual_dark">
          <geom material="dark"/>
        </default>
      </default>
      <default class="collision">
        <geom type="capsule" group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="light" rgba="0.82 0.84 0.86 1"/>
    <material name="dark" rgba="0.25 0.32 0.4 1"/>
    <material name="smr" rgba="0.85 0.85 0.9 1" specular="1" shininess="1"/>
  </asset>

  <worldbody>
    <body name="base" childclass="ur5e">
      <inertial pos="0 0 0.043" mass="2.9" diaginertia="0.00587 0.00587 0.00816"/>
      <geom class="visual_dark" size="0.075" fromto="0 0 0 0 0 0.086"/>
      <geom class="collision" type="box" size="0.079 0.079 0" fromto="0 0 -0.004 0 0 0.09"/>
      <body name="shoulder_link">
        <inertial pos="0 -0.00193 0.13689" mass="3.761" diaginertia="0.00984 0.00803 0.00858"/>
        <joint name="shoulder_pan_joint" class="size3"/>
        <geom class="visual" size="0.06" fromto="0 0 0.086 0 0 0.1625"/>
        <geom class="collision" size="0.064" fromto="0 0 0.10162 0 0 0.14688"/>
        <geom class="visual" size="0.06" fromto="0 0.065 0.1625 0 -0.075 0.1625"/>
        <geom class="collision" size="0.064" fromto="0 0.04938 0.1625 0 -0.05938 0.1625"/>
        <body name="upper_arm_link" pos="0 0 0.1625" quat="1 1 0 0">
          <inertial pos="-0.2125 0 0.11336" mass="8.058" diaginertia="0.0156 0.234 0.229"/>
          <joint name="shoulder_lift_joint" class="size3"/>
          <geom class="visual_dark" size="0.06" fromto="0 0 0.08 0 0 0.19"/>
          <geom class="collision" size="0.064" fromto="0 0 0.09562 0 0 0.17438"/>
          <geom class="visual" size="0.044" fromto="-0.05 0 0.138 -0.375 0 0.138"/>
          <geom class="collision" size="0.048" fromto="-0.063416 0 0.138 -0.361584 0 0.138"/>
          <geom class="visual_dark" size="0.05" fromto="-0.425 0 0.085 -0.425 0 0.19"/>
          <geom class="collision" size="0.054" fromto="-0.425 0 0.099283 -0.425 0 0.175717"/>
          <body name="forearm_link" pos="-0.425 0 0">
            <inertial pos="-0.2422 0 0.0265" mass="2.846" diaginertia="0.00404 0.085 0.0836"/>
            <joint name="elbow_joint" class="size3"/>
            <geom class="visual" size="0.05" fromto="0 0 -0.045 0 0 0.08"/>
            <geom class="collision" size="0.054" fromto="0 0 -0.030717 0 0 0.065717"/>
            <geom class="visual" size="0.038" fromto="-0.04 0 0.01 -0.35 0 0.01"/>
            <geom class="collision" size="0.042" fromto="-0.05249 0 0.01 -0.33751 0 0.01"/>
            <geom class="visual_dark" size="0.045" fromto="-0.3922 0 -0.035 -0.3922 0 0.06"/>
            <geom class="collision" size="0.049" fromto="-0.3922 0 -0.021435 -0.3922 0 0.046435"/>
            <body name="wrist_1_link" pos="-0.3922 0 0">
              <inertial pos="0 -0.01634 0.1315" mass="1.37" diaginertia="0.00265 0.00229 0.00175"/>
              <joint name="wrist_1_joint" class="size1"/>
              <geom class="visual" size="0.045" fromto="0 0 0.065 0 0 0.178"/>
              <geom class="collision" size="0.049" fromto="0 0 0.078565 0 0 0.164435"/>
              <body name="wrist_2_link" pos="0 0 0.1333" quat="1 1 0 0">
                <inertial pos="0 0.01634 0.0979" mass="1.3" diaginertia="0.00198 0.00163 0.00166"/>
                <joint name="wrist_2_joint" class="size1"/>
                <geom class="visual_dark" size="0.045" fromto="0 0 0.05 0 0 0.1447"/>
                <geom class="collision" size="0.049" fromto="0 0 0.063565 0 0 0.131135"/>
                <body name="wrist_3_link" pos="0 0 0.0997" quat="1 -1 0 0">
                  <inertial pos="0 0 0.098441" mass="0.365" diaginertia="0.000509 0.000509 0.000354"/>
                  <joint name="wrist_3_joint" class="size1"/>
                  <geom class="visual" size="0.045" fromto="0 0 0.0477 0 0 0.0916"/>
                  <geom class="collision" size="0.049" fromto="0 0 0.061265 0 0 0.078035"/>
                  <geom class="visual_dark" size="0.0315" fromto="0 0 0.0916 0 0 0.0996"/>
                  <geom class="collision" type="sphere" size="0.033753" pos="0 0 0.0956"/>
                  <body name="tool0" pos="0 0 0.0996">
                    <inertial pos="0.034 0 0.073" mass="0.3" diaginertia="0.0003 0.0004 0.00015"/>
                    <geom class="visual_dark" size="0.0315" fromto="0 0 0 0 0 0.008"/>
                    <geom class="collision" type="sphere" size="0.033753" pos="0 0 0.004"/>
                    <geom class="visual_dark" type="capsule" size="0.008" fromto="0 0 0.008 0 0 0.075"/>
                    <geom class="collision" size="0.012" fromto="0 0 0.008 0 0 0.075"/>
                    <geom class="visual_dark" type="capsule" size="0.008" fromto="0 0 0.075 0.05 0 0.085"/>
                    <geom class="collision" size="0.012" fromto="0 0 0.075 0.05 0 0.085"/>
                    <site name="attachment_site" size="0.005" rgba="1 0 0 1" group="4"/>
                    <site name="smr" pos="0.05 0 0.1" size="0.0191" material="smr" group="2"/>
                    <geom class="collision" type="sphere" size="0.0231" pos="0.05 0 0.1"/>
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
    <exclude body1="base" body2="shoulder_link"/>
    <!-- Links that are not adjacent but that no pose of the joint ranges brings apart (their
         visual shapes stay 17.2 mm, 28.7 mm and 9.7-27.6 mm apart at every pose): the
         joints between them turn them about their own axes, so no clearance can be kept
         between them and none is needed (README.md, "Collision geometry"). -->
    <exclude body1="base" body2="upper_arm_link"/>
    <exclude body1="forearm_link" body2="wrist_2_link"/>
    <exclude body1="wrist_1_link" body2="wrist_3_link"/>
  </contact>

  <actuator>
    <position name="actuator1" joint="shoulder_pan_joint" class="size3"/>
    <position name="actuator2" joint="shoulder_lift_joint" class="size3"/>
    <position name="actuator3" joint="elbow_joint" class="size3"/>
    <position name="actuator4" joint="wrist_1_joint" class="size1"/>
    <position name="actuator5" joint="wrist_2_joint" class="size1"/>
    <position name="actuator6" joint="wrist_3_joint" class="size1"/>
  </actuator>

  <custom>
    <!-- The rated payload's weight, 5 kg × 9.81 m/s² (README): the largest load of the testbed's
         scenarios on this robot (docs/scenarios.md, "Any robot"). -->
    <text name="testbed:rated_force_N" data="49.05"/>
    <!-- The joint stiffness is the position actuators' kp, the virtual-joint springs
         (kp = 1 / compliance): the strain-wave gears' catalogue stiffness, an assumption (README, "Joint compliance"). -->
    <text name="testbed:kp_is_stiffness" data="true"/>
    <!-- Each axis's maximum speed, in the controller's angles and in chain order, [deg/s]:
         the README's "Joint limits and torques" (UR5e user manual, e-Series 5.8). The export-program command times the PTP moves between poses by them. -->
    <numeric name="testbed:joint_speed_deg_s" data="180 180 180 180 180 180"/>
    <!-- Who makes the arm and the language its controller is programmed in: export-program
         writes KRL only for a KUKA controller that runs KRL (docs/robot.md). -->
    <text name="testbed:maker" data="Universal Robots"/>
    <text name="testbed:robot_language" data="URScript"/>
  </custom>

  <keyframe>
    <key name="home" qpos="-1.5707963267948966 -1.5707963267948966 1.5707963267948966 -1.5707963267948966 -1.5707963267948966 0"
      ctrl="-1.5707963267948966 -1.5707963267948966 1.5707963267948966 -1.5707963267948966 -1.5707963267948966 0"/>
    <key name="test" qpos="0.4 -1.2 1.6 -1.9 -1.4 0.6"
      ctrl="0.4 -1.2 1.6 -1.9 -1.4 0.6"/>
  </keyframe>
</mujoco>
