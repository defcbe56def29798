<!-- proprio's collision node for the iiwa14: roslaunch proprio_ros iiwa14.launch
     (after: source build/ros/setup.bash). Arguments override the parameter file. -->
<launch>
  <arg name="joint_states" default="/iiwa/joint_states"/>
  <arg name="external_torque" default=""/>
  <arg name="localizer" default="surface"/>
  <arg name="learned_models" default="default"/>
  <arg name="calibration" default=""/>
  <arg name="adaptive_thresholds" default="auto"/>
  <arg name="reaction" default="none"/>
  <arg name="collision_ratio" default="1.0"/>
  <arg name="node_name" default="proprio"/>
  <node pkg="proprio_ros" type="proprio_node" name="$(arg node_name)" output="screen" required="true">
    <rosparam command="load" file="$(find proprio_ros)/config/iiwa14.yaml"/>
    <param name="joint_states_topic" value="$(arg joint_states)"/>
    <param name="external_torque_topic" value="$(arg external_torque)"/>
    <param name="localizer" value="$(arg localizer)"/>
    <param name="learned_models" value="$(arg learned_models)"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="adaptive_thresholds" value="$(arg adaptive_thresholds)"/>
    <param name="reaction" value="$(arg reaction)"/>
    <param name="collision_ratio" value="$(arg collision_ratio)"/>
  </node>
</launch>
