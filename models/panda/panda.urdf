<?xml version="1.0"?>
<!-- Franka Emika Panda -->
<!-- Written for proprio from public figures (see docs/models.md). Same robot as panda.xml. -->
<robot name="panda">
  <link name="link0">
    <collision><origin xyz="0 0 0.060000000000000005" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.06"/></geometry></collision>
    <collision><origin xyz="0 0 0.029999999999999999" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry></collision>
    <collision><origin xyz="0 0 0.090000000000000011" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0.33300000000000002" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.003875 0.002081 -0.047620000000000003" rpy="0 0 0"/><mass value="4.970684"/><inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/></inertial>
    <collision><origin xyz="0 0 -0.071500000000000008" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.143"/></geometry></collision>
    <collision><origin xyz="0 0 -0.14300000000000002" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="-0.0031410000000000001 -0.028719999999999999 0.0034949999999999998" rpy="0 0 0"/><mass value="0.646926"/><inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.12"/></geometry></collision>
    <collision><origin xyz="0 0 -0.059999999999999998" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision><origin xyz="0 0 0.059999999999999998" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision><origin xyz="0 -0.074999999999999997 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.065" length="0.15"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry></collision>
    <collision><origin xyz="0 -0.14999999999999999 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0.027518000000000001 0.039252000000000002 -0.066502000000000006" rpy="0 0 0"/><mass value="3.228604"/><inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/></inertial>
    <collision><origin xyz="0 0 -0.085000000000000006" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.17"/></geometry></collision>
    <collision><origin xyz="0 0 -0.17000000000000001" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0.041250000000000002 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.06" length="0.0825"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0.082500000000000004 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.082500000000000004 0 0" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="-0.053170000000000002 0.104419 0.027453999999999999" rpy="0 0 0"/><mass value="3.587895"/><inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 -0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0 0 0.050000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="-0.041250000000000002 0.029999999999999999 0" rpy="-1.5707963267948966 -0.94200004037946372 0.94200004037946383"/><geometry><cylinder radius="0.06" length="0.1020110288"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="-0.082500000000000004 0.059999999999999998 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.082500000000000004 0.38400000000000001 0" rpy="-1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="link5">
    <inertial><origin xyz="-0.011953 0.041064999999999997 -0.038436999999999999" rpy="0 0 0"/><mass value="1.225946"/><inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/></inertial>
    <collision><origin xyz="0 0 -0.17000000000000001" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.3"/></geometry></collision>
    <collision><origin xyz="0 0 -0.32000000000000001" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0 0 -0.02" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0 0.080000000000000002 -0.17499999999999999" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.11"/></geometry></collision>
    <collision><origin xyz="0 0.080000000000000002 -0.23000000000000001" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><origin xyz="0 0.080000000000000002 -0.12" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="link6">
    <inertial><origin xyz="0.060149000000000001 -0.014116999999999999 -0.010517" rpy="0 0 0"/><mass value="1.666555"/><inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/></inertial>
    <collision><origin xyz="0 0 -0.005000000000000001" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.07"/></geometry></collision>
    <collision><origin xyz="0 0 -0.040000000000000001" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0 0 0.029999999999999999" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0.043999999999999997 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.05" length="0.088"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.087999999999999995 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.087999999999999995 0 0" rpy="1.5707963267948963 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="link7">
    <inertial><origin xyz="0.010517 -0.0042519999999999997 0.061596999999999999" rpy="0 0 0"/><mass value="0.735522"/><inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/></inertial>
    <collision><origin xyz="0 0 0.053499999999999999" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.107"/></geometry></collision>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision><origin xyz="0 0 0.107" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="flange_joint" type="fixed"><parent link="link7"/><child link="flange"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="flange"/>
</robot>
