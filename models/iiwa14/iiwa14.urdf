<?xml version="1.0"?>
<!-- KUKA LBR iiwa 14 R820 -->
<!-- Written for proprio from public figures (see docs/models.md). Same robot as iiwa14.xml. -->
<robot name="iiwa14">
  <link name="link0">
    <collision><origin xyz="0 0 0.065000000000000002" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.07"/></geometry></collision>
    <collision><origin xyz="0 0 0.029999999999999999" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.10000000000000001" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="320" velocity="1.483529864"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 -0.029999999999999999 0.12" rpy="0 0 0"/><mass value="5.76"/><inertia ixx="0.0333" ixy="0" ixz="0" iyy="0.033" iyz="0" izz="0.0123"/></inertial>
    <collision><origin xyz="0 0 0.11125" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.1825"/></geometry></collision>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.20250000000000001" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.20250000000000001" rpy="1.5707963267948963 0 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="320" velocity="1.483529864"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.00029999999999999997 0.058999999999999997 0.042000000000000003" rpy="0 0 0"/><mass value="6.35"/><inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.0304" iyz="0" izz="0.011"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.12"/></geometry></collision>
    <collision><origin xyz="0 0 -0.059999999999999998" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.059999999999999998" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
    <collision><origin xyz="0 0.10224999999999999 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.2045"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry></collision>
    <collision><origin xyz="0 0.20449999999999999 0" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0.20449999999999999 0" rpy="1.5707963267948963 0 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="176" velocity="1.745329252"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0.029999999999999999 0.13" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/></inertial>
    <collision><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.2155"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.08"/></geometry></collision>
    <collision><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.08"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="176" velocity="1.308996939"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0.067000000000000004 0.034000000000000002" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.085" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 -0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.085"/></geometry></collision>
    <collision><origin xyz="0 0 0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.085"/></geometry></collision>
    <collision><origin xyz="0 0.092249999999999999 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.075" length="0.1845"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.075"/></geometry></collision>
    <collision><origin xyz="0 0.1845 0" rpy="0 0 0"/><geometry><sphere radius="0.075"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0.1845 0" rpy="1.5707963267948963 0 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="110" velocity="2.268928028"/>
  </joint>
  <link name="link5">
    <inertial><origin xyz="0.0001 0.021000000000000001 0.075999999999999998" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/></inertial>
    <collision><origin xyz="0 0 0.10775" rpy="0 0 0"/><geometry><cylinder radius="0.075" length="0.2155"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.075"/></geometry></collision>
    <collision><origin xyz="0 0 0.2155" rpy="0 0 0"/><geometry><sphere radius="0.075"/></geometry></collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="40" velocity="2.35619449"/>
  </joint>
  <link name="link6">
    <inertial><origin xyz="0 0.00059999999999999995 0.00040000000000000002" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 -0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision><origin xyz="0 0 0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision><origin xyz="0 0.0275 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.055"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0 0.055 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0.081000000000000003 0" rpy="1.5707963267948963 0 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326191" upper="3.054326191" effort="40" velocity="2.35619449"/>
  </joint>
  <link name="link7">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.06"/></geometry></collision>
    <collision><origin xyz="0 0 -0.01" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0 0 0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="flange_joint" type="fixed"><parent link="link7"/><child link="flange"/><origin xyz="0 0 0.044999999999999998" rpy="0 0 0"/></joint>
  <link name="flange"/>
</robot>
