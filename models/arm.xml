<!--
  Right arm for upper-limb joint-angle estimation: thorax, upper arm, forearm (ulna side), radius, hand.
  Driven by a motion table (simgen/scenarios/arm_motion.csv, written by scripts/make_arm_motion.py).

  Nominal subject: 1.75 m. Segment lengths: shoulder (glenohumeral centre) 0.17 m lateral of and 0.15 m below
  the thorax origin, humerus 0.30 m (shoulder to elbow), forearm 0.26 m (elbow to wrist). Geoms are visual
  only (no contacts; density 1000, masses only matter for the compiler): the motion is prescribed.

  Frames. World W is ENU (z up, gravity -z_W); the subject faces +x_W, so their right is -y_W. Every segment
  frame is ISB-like for a right arm: X anterior, Y superior, Z to the right (lateral). At qpos0 (arm hanging
  down, elbow extended, palm facing the thigh, thumb forward) all segment frames coincide in orientation: the
  thorax body is turned +90 deg about x_W (as the pelvis of lower_limb.xml), mapping X->x_W, Y->z_W, Z->-y_W,
  and every child body has the identity orientation in its parent. The thorax origin is at 1.3 m.

  Joints (qpos addresses in brackets):
    thorax             free  [0-6]   thorax position in W (m) and orientation q_W,thorax (w, x, y, z); its qpos0 is
                                     (0, 0, 1.3, 0.7071, 0.7071, 0, 0), the body's pos and quat below
    shoulder           ball  [7-10]  q_thorax,upper_arm (w, x, y, z); identity at qpos0
    elbow_flexion      hinge [11]    about +Z: a positive angle swings the hanging forearm forward (+X): flexion
    forearm_pronation  hinge [12]    about +Y (the forearm's long axis, through the elbow): a positive angle turns
                                     the palm from the thigh (-Z) backwards (-X): pronation of a right forearm
    wrist_flexion      hinge [13]    about the hand's +Z: a positive angle swings the hand forward (+X)
    wrist_deviation    hinge [14]    about the hand's +X (after wrist_flexion: intrinsic Z then X'): a positive
                                     angle swings the hand medially (-Z), towards the thigh
  With the palm facing the thigh at qpos0, the +Z wrist hinge moves the hand towards the thumb side and the +X
  hinge towards the palm; the names follow the ISB axes (flexion about Z, deviation about X) of the hand frame.

  IMU sites (the site frame is the sensor frame S, docs/conventions.md), sensor axes in segment axes, each a few
  cm from the joint axes so the accelerometers see lever-arm terms:
    imu_thorax: sternum,                         z_S anterior (+X),        x_S up (+Y)
    imu_upper:  lateral mid-humerus,             z_S lateral (+Z),         x_S down (-Y)
    imu_fore:   proximal forearm, ulna side      z_S posterolateral,       x_S down (-Y)
                (body forearm: it does not see pronation)
    imu_hand:   dorsum of the hand               z_S out of the dorsum (+Z), x_S up, towards the wrist (+Y)
  No <sensor> block: simgen derives the gyroscope and accelerometer signals of sensor-less sites itself.
-->
<mujoco model="arm">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81" timestep="0.002" magnetic="0 0 0"/>
  <default>
    <geom density="1000" rgba="0.8 0.7 0.6 1" contype="0" conaffinity="0"/>
    <site type="box" size="0.0135 0.0185 0.0065" rgba="0.9 0.3 0.2 1"/>
    <!-- Ranges document the anatomical span (wider than the motion); limits are off: the motion is prescribed. -->
    <joint limited="false" damping="0"/>
  </default>
  <worldbody>
    <body name="thorax" pos="0 0 1.3" quat="0.70710678118654757 0.70710678118654757 0 0">
      <joint name="thorax" type="free"/>
      <geom name="thorax_geom" type="box" size="0.1 0.24 0.15" pos="-0.01 -0.2 0"/>
      <site name="imu_thorax" pos="0.1 -0.1 0" xyaxes="0 1 0 0 0 1"/>
      <body name="upper_arm" pos="0 -0.15 0.17">
        <joint name="shoulder" type="ball" range="0 2.6"/>
        <geom name="upper_arm_geom" type="capsule" fromto="0 0 0 0 -0.3 0" size="0.045"/>
        <site name="imu_upper" pos="0 -0.15 0.052" xyaxes="0 -1 0 1 0 0"/>
        <body name="forearm" pos="0 -0.3 0">
          <joint name="elbow_flexion" type="hinge" axis="0 0 1" range="-0.2 2.6"/>
          <geom name="ulna_geom" type="capsule" fromto="-0.012 0 0 -0.012 -0.26 0" size="0.022"/>
          <site name="imu_fore" pos="-0.03 -0.07 0.022" xyaxes="0 -1 0 0.70710678118654757 0 0.70710678118654757"/>
          <body name="radius" pos="0 0 0">
            <joint name="forearm_pronation" type="hinge" axis="0 1 0" range="-1.6 1.6"/>
            <geom name="radius_geom" type="capsule" fromto="0.014 -0.02 0 0.014 -0.25 0" size="0.02"/>
            <body name="hand" pos="0 -0.26 0">
              <joint name="wrist_flexion" type="hinge" axis="0 0 1" range="-1.4 1.4"/>
              <joint name="wrist_deviation" type="hinge" axis="1 0 0" range="-0.6 0.6"/>
              <geom name="hand_geom" type="box" size="0.045 0.09 0.015" pos="0 -0.09 0"/>
              <site name="imu_hand" pos="0.005 -0.05 0.0215" xyaxes="0 1 0 -1 0 0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
