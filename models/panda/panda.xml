<!-- Franka Emika Panda -->
<!-- Written for proprio from public figures (see docs/models.md). Generated together with panda.urdf: keep both in step. -->
<mujoco model="panda">
  <compiler angle="radian"/>
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <default>
    <joint type="hinge" axis="0 0 1" limited="true" damping="0" armature="0"/>
    <geom type="capsule" rgba="0.85 0.85 0.85 1" contype="1" conaffinity="1" group="3"/>
  </default>
  <custom>
    <numeric name="proprio_velocity_limit" data="2.1749999999999998 2.1749999999999998 2.1749999999999998 2.1749999999999998 2.6099999999999999 2.6099999999999999 2.6099999999999999"/>
    <numeric name="proprio_acceleration_limit" data="15 7.5 10 12.5 15 20 20"/>
  </custom>
  <worldbody>
    <body name="link0">
      <geom name="link0_c0" fromto="0 0 0.029999999999999999 0 0 0.090000000000000011" size="0.09"/>
      <body name="link1" pos="0 0 0.33300000000000002" quat="1 0 0 0">
        <!-- principal axes of the full inertia tensor (0.70337000000000005 0.70660999999999996 0.0091170000000000001 -0.00013899999999999999 0.0067720000000000002 0.019168999999999999), exact to double precision -->
        <inertial pos="0.003875 0.002081 -0.047620000000000003" quat="0.50121769234226765 -0.49386953843305775 -0.49224657463339216 -0.51241293275316802" mass="4.970684" diaginertia="0.0085245562775430137 0.70343542923385627 0.70713701448860067"/>
        <joint name="joint1" pos="0 0 -0.193" range="-2.8973 2.8973"/>
        <geom name="link1_c0" fromto="0 0 -0.14300000000000002 0 0 0" size="0.07"/>
        <body name="link2" pos="0 0 0" quat="0.70710678118654746 -0.70710678118654746 0 0">
          <!-- principal axes of the full inertia tensor (0.0079620000000000003 0.02811 0.025995000000000001 -0.0039249999999999997 0.010253999999999999 0.00070399999999999998), exact to double precision -->
          <inertial pos="-0.0031410000000000001 -0.028719999999999999 0.0034949999999999998" quat="-0.20580509425502821 0.95345790472118985 0.032029992774809758 -0.21802836206834011" mass="0.646926" diaginertia="0.0027342504979895161 0.028300106936833859 0.031032642565176634"/>
          <joint name="joint2" pos="0 0 0" range="-1.7627999999999999 1.7627999999999999"/>
          <geom name="link2_c0" fromto="0 0 -0.059999999999999998 0 0 0.059999999999999998" size="0.07"/>
          <geom name="link2_c1" fromto="0 0 0 0 -0.14999999999999999 0" size="0.065"/>
          <body name="link3" pos="0 -0.316 0" quat="0.70710678118654746 0.70710678118654746 0 0">
            <!-- principal axes of the full inertia tensor (0.037241999999999997 0.036155 0.010829999999999999 -0.0047609999999999996 -0.011396 -0.012805), exact to double precision -->
            <inertial pos="0.027518000000000001 0.039252000000000002 -0.066502000000000006" quat="0.50337486044499313 0.29041981889885593 0.49378178099675357 -0.64687682863000551" mass="3.228604" diaginertia="0.0012463544407238334 0.041479257270665593 0.041501388288610566"/>
            <joint name="joint3" pos="0 0 -0.316" range="-2.8973 2.8973"/>
            <geom name="link3_c0" fromto="0 0 -0.17000000000000001 0 0 0" size="0.06"/>
            <geom name="link3_c1" fromto="0 0 0 0.082500000000000004 0 0" size="0.06"/>
            <body name="link4" pos="0.082500000000000004 0 0" quat="0.70710678118654746 0.70710678118654746 0 0">
              <!-- principal axes of the full inertia tensor (0.025853000000000001 0.019552 0.028323000000000001 0.007796 -0.0013320000000000001 0.0086409999999999994), exact to double precision -->
              <inertial pos="-0.053170000000000002 0.104419 0.027453999999999999" quat="0.0040275810074820563 0.52805582516622596 0.75330864432325484 -0.39200371233842191" mass="3.587895" diaginertia="0.010620083333833179 0.028148276242039763 0.034959640424127039"/>
              <joint name="joint4" pos="0 0 0" range="-3.0718000000000001 -0.069800000000000001"/>
              <geom name="link4_c0" fromto="0 0 -0.050000000000000003 0 0 0.050000000000000003" size="0.06"/>
              <geom name="link4_c1" fromto="0 0 0 -0.082500000000000004 0.059999999999999998 0" size="0.06"/>
              <body name="link5" pos="-0.082500000000000004 0.38400000000000001 0" quat="0.70710678118654746 -0.70710678118654746 0 0">
                <!-- principal axes of the full inertia tensor (0.035548999999999997 0.029474 0.0086269999999999993 -0.002117 -0.0040369999999999998 0.00022900000000000001), exact to double precision -->
                <inertial pos="-0.011953 0.041064999999999997 -0.038436999999999999" quat="0.10835180238847324 0.74899007921421368 -0.091104973424404392 0.6472817253524108" mass="1.225946" diaginertia="0.0080343704726079865 0.028853091260661556 0.036762538266730434"/>
                <joint name="joint5" pos="0 0 -0.38400000000000001" range="-2.8973 2.8973"/>
                <geom name="link5_c0" fromto="0 0 -0.32000000000000001 0 0 -0.02" size="0.055"/>
                <geom name="link5_c1" fromto="0 0.080000000000000002 -0.23000000000000001 0 0.080000000000000002 -0.12" size="0.04"/>
                <body name="link6" pos="0 0 0" quat="0.70710678118654746 0.70710678118654746 0 0">
                  <!-- principal axes of the full inertia tensor (0.001964 0.0043540000000000002 0.0054330000000000003 0.00010900000000000001 -0.001158 0.00034099999999999999), exact to double precision -->
                  <inertial pos="0.060149000000000001 -0.014116999999999999 -0.010517" quat="0.98386767765031324 -0.091781101746886862 -0.14478662523995428 -0.051161072982611147" mass="1.666555" diaginertia="0.0015978650692349981 0.0043103737041972458 0.0058427612265677551"/>
                  <joint name="joint6" pos="0 0 0" range="-0.017500000000000002 3.7524999999999999"/>
                  <geom name="link6_c0" fromto="0 0 -0.040000000000000001 0 0 0.029999999999999999" size="0.055"/>
                  <geom name="link6_c1" fromto="0 0 0 0.087999999999999995 0 0" size="0.05"/>
                  <body name="link7" pos="0.087999999999999995 0 0" quat="0.70710678118654746 0.70710678118654746 0 0">
                    <!-- principal axes of the full inertia tensor (0.012515999999999999 0.010026999999999999 0.0048149999999999998 -0.000428 -0.001196 -0.00074100000000000001), exact to double precision -->
                    <inertial pos="0.010517 -0.0042519999999999997 0.061596999999999999" quat="0.091860790197955969 0.75398657508423572 0.015908110650689766 0.6502405492065817" mass="0.735522" diaginertia="0.00451802998091931 0.010105477144356218 0.012734492874724472"/>
                    <joint name="joint7" pos="0 0 0" range="-2.8973 2.8973"/>
                    <geom name="link7_c0" fromto="0 0 0 0 0 0.107" size="0.045"/>
                    <site name="flange" pos="0 0 0.107" size="0.01"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor1" joint="joint1" ctrllimited="true" ctrlrange="-87 87" forcelimited="true" forcerange="-87 87"/>
    <motor name="motor2" joint="joint2" ctrllimited="true" ctrlrange="-87 87" forcelimited="true" forcerange="-87 87"/>
    <motor name="motor3" joint="joint3" ctrllimited="true" ctrlrange="-87 87" forcelimited="true" forcerange="-87 87"/>
    <motor name="motor4" joint="joint4" ctrllimited="true" ctrlrange="-87 87" forcelimited="true" forcerange="-87 87"/>
    <motor name="motor5" joint="joint5" ctrllimited="true" ctrlrange="-12 12" forcelimited="true" forcerange="-12 12"/>
    <motor name="motor6" joint="joint6" ctrllimited="true" ctrlrange="-12 12" forcelimited="true" forcerange="-12 12"/>
    <motor name="motor7" joint="joint7" ctrllimited="true" ctrlrange="-12 12" forcelimited="true" forcerange="-12 12"/>
  </actuator>
</mujoco>
