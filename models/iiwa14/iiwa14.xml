<!-- KUKA LBR iiwa 14 R820 -->
<!-- Written for proprio from public figures (see docs/models.md). Generated together with iiwa14.urdf: keep both in step. -->
<mujoco model="iiwa14">
  <compiler angle="radian"/>
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <default>
    <joint type="hinge" axis="0 0 1" limited="true" damping="0" armature="0"/>
    <geom type="capsule" rgba="0.85 0.85 0.85 1" contype="1" conaffinity="1" group="3"/>
  </default>
  <custom>
    <numeric name="proprio_velocity_limit" data="1.483529864 1.483529864 1.745329252 1.308996939 2.268928028 2.35619449 2.35619449"/>
    <numeric name="proprio_acceleration_limit" data="8.57 8.57 8.74 11.36 12.23 15.72 15.72"/>
  </custom>
  <worldbody>
    <body name="link0">
      <geom name="link0_c0" fromto="0 0 0.03 0 0 0.1" size="0.1"/>
      <body name="link1" pos="0 0 0.1575" quat="1 0 0 0">
        <inertial pos="0 -0.03 0.12" mass="5.76" diaginertia="0.0333 0.033 0.0123"/>
        <joint name="joint1" pos="0 0 0" range="-2.967059728 2.967059728"/>
        <geom name="link1_c0" fromto="0 0 0.02 0 0 0.2025" size="0.1"/>
        <body name="link2" pos="0 0 0.2025" quat="0 0 0.7071067812 0.7071067812">
          <inertial pos="0.0003 0.059 0.042" mass="6.35" diaginertia="0.0305 0.0304 0.011"/>
          <joint name="joint2" pos="0 0 0" range="-2.094395102 2.094395102"/>
          <geom name="link2_c0" fromto="0 0 -0.06 0 0 0.06" size="0.1"/>
          <geom name="link2_c1" fromto="0 0 0 0 0.2045 0" size="0.09"/>
          <body name="link3" pos="0 0.2045 0" quat="0 0 0.7071067812 0.7071067812">
            <inertial pos="0 0.03 0.13" mass="3.5" diaginertia="0.025 0.0238 0.0076"/>
            <joint name="joint3" pos="0 0 0" range="-2.967059728 2.967059728"/>
            <geom name="link3_c0" fromto="0 0 0 0 0 0.2155" size="0.08"/>
            <body name="link4" pos="0 0 0.2155" quat="0.7071067812 0.7071067812 0 0">
              <inertial pos="0 0.067 0.034" mass="3.5" diaginertia="0.017 0.0164 0.006"/>
              <joint name="joint4" pos="0 0 0" range="-2.094395102 2.094395102"/>
              <geom name="link4_c0" fromto="0 0 -0.05 0 0 0.05" size="0.085"/>
              <geom name="link4_c1" fromto="0 0 0 0 0.1845 0" size="0.075"/>
              <body name="link5" pos="0 0.1845 0" quat="0 0 0.7071067812 0.7071067812">
                <inertial pos="0.0001 0.021 0.076" mass="3.5" diaginertia="0.01 0.0087 0.00449"/>
                <joint name="joint5" pos="0 0 0" range="-2.967059728 2.967059728"/>
                <geom name="link5_c0" fromto="0 0 0 0 0 0.2155" size="0.075"/>
                <body name="link6" pos="0 0 0.2155" quat="0.7071067812 0.7071067812 0 0">
                  <inertial pos="0 0.0006 0.0004" mass="1.8" diaginertia="0.0049 0.0047 0.0036"/>
                  <joint name="joint6" pos="0 0 0" range="-2.094395102 2.094395102"/>
                  <geom name="link6_c0" fromto="0 0 -0.05 0 0 0.05" size="0.07"/>
                  <geom name="link6_c1" fromto="0 0 0 0 0.081 0" size="0.065"/>
                  <body name="link7" pos="0 0.081 0" quat="0 0 0.7071067812 0.7071067812">
                    <inertial pos="0 0 0.02" mass="1.2" diaginertia="0.001 0.001 0.001"/>
                    <joint name="joint7" pos="0 0 0" range="-3.054326191 3.054326191"/>
                    <geom name="link7_c0" fromto="0 0 0 0 0 0.045" size="0.06"/>
                    <site name="flange" pos="0 0 0.045" size="0.01"/>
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
    <motor name="motor1" joint="joint1" ctrllimited="true" ctrlrange="-320 320" forcelimited="true" forcerange="-320 320"/>
    <motor name="motor2" joint="joint2" ctrllimited="true" ctrlrange="-320 320" forcelimited="true" forcerange="-320 320"/>
    <motor name="motor3" joint="joint3" ctrllimited="true" ctrlrange="-176 176" forcelimited="true" forcerange="-176 176"/>
    <motor name="motor4" joint="joint4" ctrllimited="true" ctrlrange="-176 176" forcelimited="true" forcerange="-176 176"/>
    <motor name="motor5" joint="joint5" ctrllimited="true" ctrlrange="-110 110" forcelimited="true" forcerange="-110 110"/>
    <motor name="motor6" joint="joint6" ctrllimited="true" ctrlrange="-40 40" forcelimited="true" forcerange="-40 40"/>
    <motor name="motor7" joint="joint7" ctrllimited="true" ctrlrange="-40 40" forcelimited="true" forcerange="-40 40"/>
  </actuator>
</mujoco>
