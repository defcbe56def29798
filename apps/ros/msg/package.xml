<?xml version="1.0"?>
<package format="2">
  <name>proprio_msgs</name>
  <version>0.1.0</version>
  <description>proprio's ROS messages: CollisionEvent (the event of DATASET.md) and
    CollisionState (per input sample).</description>
  <maintainer email="proprio@example.org">proprio</maintainer>
  <license>Apache-2.0</license>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
</package>
