<?xml version="1.0"?>
<package format="2">
  <name>proprio_ros</name>
  <version>0.1.0</version>
  <description>proprio's ROS 1 collision node: JointState in; collision state, events, contact
    force, point and marker out. A thin adapter over the proprio core library.</description>
  <maintainer email="proprio@example.org">proprio</maintainer>
  <license>Apache-2.0</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>proprio_msgs</depend>
</package>
