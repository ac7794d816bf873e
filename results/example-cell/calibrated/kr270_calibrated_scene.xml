<mujoco model="kuka_kr270 scene (calibrated)">
  <!--
  The calibrated robot kr270_calibrated.xml in its scene. The body 'tracker' is the tracker frame at its identified placement in the robot's base frame (the world here): a point's coordinates in its frame are what the tracker reads.
-->
  <include file="kr270_calibrated.xml" />

  <statistic center="1.2 0 1.0" extent="3.2" />

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0" />
    <rgba haze="0.15 0.25 0.35 1" />
    <global azimuth="-130" elevation="-20" offwidth="1280" offheight="960" />
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072" />
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300" />
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0" />
  </asset>

  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true" />
    <light pos="3 -3 4" dir="-0.5 0.5 -0.7" diffuse="0.4 0.4 0.4" />
    <light pos="4 4 3" dir="-0.6 -0.6 -0.5" diffuse="0.25 0.25 0.25" castshadow="false" />
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" />
    <camera name="overview" pos="4.11 -3.913 2.383" xyaxes="0.783 0.622 0 -0.172 0.216 0.961" />
    <body name="tracker" pos="3.4840516845942293 -2.021359367754333 1.5027245916583352" quat="0.9999902657825832 0.0036396200056877555 -0.00249427822768063 9.078313307493332e-06">
      <site name="tracker" size="0.05" rgba="1 0.5 0 1" />
    </body>
  </worldbody>
</mujoco>
