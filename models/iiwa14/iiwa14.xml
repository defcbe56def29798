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
    <numeric name="proprio_velocity_limit" data="1.4835298641951802 1.4835298641951802 1.7453292519943295 1.3089969389957472 2.2689280275926285 2.3561944901923448 2.3561944901923448"/>
    <numeric name="proprio_acceleration_limit" data="8.5700000000000003 8.5700000000000003 8.7400000000000002 11.359999999999999 12.23 15.720000000000001 15.720000000000001"/>
  </custom>
  <worldbody>
    <body name="link0">
      <geom name="link0_c0" fromto="0 0 0.029999999999999999 0 0 0.10000000000000001" size="0.1"/>
      <body name="link1" pos="0 0 0.1575" quat="1 0 0 0">
        <inertial pos="0 -0.029999999999999999 0.12" mass="5.76" diaginertia="0.033300000000000003 0.033000000000000002 0.0123"/>
        <joint name="joint1" pos="0 0 0" range="-2.9670597283903604 2.9670597283903604"/>
        <geom name="link1_c0" fromto="0 0 0.02 0 0 0.20250000000000001" size="0.1"/>
        <body name="link2" pos="0 0 0.20250000000000001" quat="0 0 0.70710678118654746 0.70710678118654746">
          <inertial pos="0.00029999999999999997 0.058999999999999997 0.042000000000000003" mass="6.35" diaginertia="0.030499999999999999 0.0304 0.010999999999999999"/>
          <joint name="joint2" pos="0 0 0" range="-2.0943951023931953 2.0943951023931953"/>
          <geom name="link2_c0" fromto="0 0 -0.059999999999999998 0 0 0.059999999999999998" size="0.1"/>
          <geom name="link2_c1" fromto="0 0 0 0 0.20449999999999999 0" size="0.09"/>
          <body name="link3" pos="0 0.20449999999999999 0" quat="0 0 0.70710678118654746 0.70710678118654746">
            <inertial pos="0 0.029999999999999999 0.13" mass="3.5" diaginertia="0.025000000000000001 0.023800000000000002 0.0076"/>
            <joint name="joint3" pos="0 0 0" range="-2.9670597283903604 2.9670597283903604"/>
            <geom name="link3_c0" fromto="0 0 0 0 0 0.2155" size="0.08"/>
            <body name="link4" pos="0 0 0.2155" quat="0.70710678118654746 0.70710678118654746 0 0">
              <inertial pos="0 0.067000000000000004 0.034000000000000002" mass="3.5" diaginertia="0.017000000000000001 0.016400000000000001 0.0060000000000000001"/>
              <joint name="joint4" pos="0 0 0" range="-2.0943951023931953 2.0943951023931953"/>
              <geom name="link4_c0" fromto="0 0 -0.050000000000000003 0 0 0.050000000000000003" size="0.085"/>
              <geom name="link4_c1" fromto="0 0 0 0 0.1845 0" size="0.075"/>
              <body name="link5" pos="0 0.1845 0" quat="0 0 0.70710678118654746 0.70710678118654746">
                <inertial pos="0.0001 0.021000000000000001 0.075999999999999998" mass="3.5" diaginertia="0.01 0.0086999999999999994 0.0044900000000000001"/>
                <joint name="joint5" pos="0 0 0" range="-2.9670597283903604 2.9670597283903604"/>
                <geom name="link5_c0" fromto="0 0 0 0 0 0.2155" size="0.075"/>
                <body name="link6" pos="0 0 0.2155" quat="0.70710678118654746 0.70710678118654746 0 0">
                  <inertial pos="0 0.00059999999999999995 0.00040000000000000002" mass="1.8" diaginertia="0.0048999999999999998 0.0047000000000000002 0.0035999999999999999"/>
                  <joint name="joint6" pos="0 0 0" range="-2.0943951023931953 2.0943951023931953"/>
                  <geom name="link6_c0" fromto="0 0 -0.050000000000000003 0 0 0.050000000000000003" size="0.07"/>
                  <geom name="link6_c1" fromto="0 0 0 0 0.055 0" size="0.06"/>
                  <body name="link7" pos="0 0.081000000000000003 0" quat="0 0 0.70710678118654746 0.70710678118654746">
                    <inertial pos="0 0 0.02" mass="1.2" diaginertia="0.001 0.001 0.001"/>
                    <joint name="joint7" pos="0 0 0" range="-3.0543261909900767 3.0543261909900767"/>
                    <geom name="link7_c0" fromto="0 0 -0.01 0 0 0.050000000000000003" size="0.055"/>
                    <site name="flange" pos="0 0 0.044999999999999998" size="0.01"/>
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
