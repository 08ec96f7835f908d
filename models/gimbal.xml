<!--
  3-DoF gimbal of Yi et al. 2021 (Sensors 21:1813), Section 3.2, Fig. 3 and 5.

  Four rigid segments in a chain, joined by three hinges with known directions:
    seg1 (base, fixed to the table) -j1 (vertical, +z_W)-> seg2 -j2 (+x_W at null)-> seg3 -j3 (+y_W at null)-> seg4
  At the null position (all hinge angles 0) every body frame is aligned with the world frame W (ENU).

  One IMU site per segment. The site frame is the sensor frame S (docs/conventions.md).
  IMU2 (on seg2) and IMU3 (on seg3) sit beside j2 as the paper mounts them:
    IMU2: x_S2 = +y_W, y_S2 = +z_W, z_S2 = +x_W   (Z axis along j2)
    IMU3: x_S3 = +z_W, y_S3 = +x_W, z_S3 = +y_W   (Y axis along j2)
  so that IMU2's X-Z plane is IMU3's Y-Z plane and the paper's Eq. 3 holds:
    T = R_S3S2 = [[0 1 0], [0 0 1], [1 0 0]]            (v_S3 = T v_S2 at the null position)
  and for a hinge angle theta of j2 (seg3 rotating by +theta about +j2), Eq. 4:
    R_S3S2(theta) = R(theta) T,  R(theta) = [[cos 0 -sin], [0 1 0], [sin 0 cos]].
  tests/simgen/gimbal_model_test.cc checks both against this geometry.

  Sites are offset from the hinge axes (lever arms of 4-12 cm), so the accelerometers see the centripetal and
  tangential terms of the motion. Masses are nominal (aluminium-like boxes); the simulation prescribes the
  motion kinematically, so they only matter for the compiler.
-->
<mujoco model="gimbal">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81" timestep="0.002" magnetic="0 0 0"/>
  <default>
    <geom density="2700" rgba="0.7 0.7 0.75 1"/>
    <site type="box" size="0.0135 0.0185 0.0065" rgba="0.9 0.3 0.2 1"/>
  </default>
  <worldbody>
    <body name="seg1">
      <geom name="base_plate" type="box" size="0.12 0.12 0.01" pos="0 0 0.01"/>
      <geom name="post" type="box" size="0.02 0.02 0.14" pos="0 0 0.16"/>
      <site name="imu1" pos="0.0 -0.0265 0.16" xyaxes="1 0 0 0 0 1"/>
      <body name="seg2" pos="0 0 0.31">
        <joint name="j1" type="hinge" axis="0 0 1"/>
        <geom name="arm2" type="box" size="0.07 0.02 0.01" pos="0.05 0 0"/>
        <site name="imu2" pos="0.05 0 0.0165" xyaxes="0 1 0 0 0 1"/>
        <body name="seg3" pos="0.12 0 0">
          <joint name="j2" type="hinge" axis="1 0 0"/>
          <geom name="arm3" type="box" size="0.01 0.08 0.02" pos="0.02 0.05 0"/>
          <site name="imu3" pos="0.0365 0.06 0" xyaxes="0 0 1 1 0 0"/>
          <body name="seg4" pos="0.02 0.12 0">
            <joint name="j3" type="hinge" axis="0 1 0"/>
            <geom name="arm4" type="box" size="0.03 0.01 0.06" pos="0 0.01 -0.05"/>
            <site name="imu4" pos="0 0.0265 -0.05" xyaxes="1 0 0 0 0 -1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <gyro name="imu1_gyr" site="imu1"/>
    <accelerometer name="imu1_acc" site="imu1"/>
    <gyro name="imu2_gyr" site="imu2"/>
    <accelerometer name="imu2_acc" site="imu2"/>
    <gyro name="imu3_gyr" site="imu3"/>
    <accelerometer name="imu3_acc" site="imu3"/>
    <gyro name="imu4_gyr" site="imu4"/>
    <accelerometer name="imu4_acc" site="imu4"/>
  </sensor>
</mujoco>
