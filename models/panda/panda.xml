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
    <numeric name="proprio_velocity_limit" data="2.175 2.175 2.175 2.175 2.61 2.61 2.61"/>
    <numeric name="proprio_acceleration_limit" data="15 7.5 10 12.5 15 20 20"/>
  </custom>
  <worldbody>
    <body name="link0">
      <geom name="link0_c0" fromto="0 0 0.03 0 0 0.09" size="0.09"/>
      <body name="link1" pos="0 0 0.333" quat="1 0 0 0">
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
        <joint name="joint1" pos="0 0 -0.193" range="-2.8973 2.8973"/>
        <geom name="link1_c0" fromto="0 0 -0.143 0 0 0" size="0.07"/>
        <body name="link2" pos="0 0 0" quat="0.7071067812 -0.7071067812 0 0">
          <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926" fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
          <joint name="joint2" pos="0 0 0" range="-1.7628 1.7628"/>
          <geom name="link2_c0" fromto="0 0 -0.06 0 0 0.06" size="0.07"/>
          <geom name="link2_c1" fromto="0 0 0 0 -0.15 0" size="0.065"/>
          <body name="link3" pos="0 -0.316 0" quat="0.7071067812 0.7071067812 0 0">
            <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604" fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
            <joint name="joint3" pos="0 0 -0.316" range="-2.8973 2.8973"/>
            <geom name="link3_c0" fromto="0 0 -0.17 0 0 0" size="0.06"/>
            <geom name="link3_c1" fromto="0 0 0 0.0825 0 0" size="0.06"/>
            <body name="link4" pos="0.0825 0 0" quat="0.7071067812 0.7071067812 0 0">
              <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895" fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
              <joint name="joint4" pos="0 0 0" range="-3.0718 -0.0698"/>
              <geom name="link4_c0" fromto="0 0 -0.05 0 0 0.05" size="0.06"/>
              <geom name="link4_c1" fromto="0 0 0 -0.0825 0.06 0" size="0.06"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.7071067812 -0.7071067812 0 0">
                <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946" fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
                <joint name="joint5" pos="0 0 -0.384" range="-2.8973 2.8973"/>
                <geom name="link5_c0" fromto="0 0 -0.32 0 0 -0.02" size="0.055"/>
                <geom name="link5_c1" fromto="0 0.08 -0.23 0 0.08 -0.12" size="0.04"/>
                <body name="link6" pos="0 0 0" quat="0.7071067812 0.7071067812 0 0">
                  <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555" fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                  <joint name="joint6" pos="0 0 0" range="-0.0175 3.7525"/>
                  <geom name="link6_c0" fromto="0 0 -0.04 0 0 0.03" size="0.055"/>
                  <geom name="link6_c1" fromto="0 0 0 0.088 0 0" size="0.05"/>
                  <body name="link7" pos="0.088 0 0" quat="0.7071067812 0.7071067812 0 0">
                    <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522" fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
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
