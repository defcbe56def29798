# proprio's messages as a ROS 2 package: copy this directory (build/ros2/proprio_msgs) into a
# colcon workspace's src/ and `colcon build --packages-select proprio_msgs`.
cmake_minimum_required(VERSION 3.8)
project(proprio_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/CollisionEvent.msg msg/CollisionState.msg msg/ReactionCommand.msg
  DEPENDENCIES std_msgs geometry_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
