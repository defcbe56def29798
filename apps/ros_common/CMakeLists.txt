# What the ROS 1 and ROS 2 nodes share: their parameters' mapping to the pipeline's options and
# the fields of an event message.
add_library(proprio_ros_common STATIC node_settings.cpp node_runner.cpp)
target_include_directories(proprio_ros_common PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(proprio_ros_common PUBLIC proprio::pipeline)
target_compile_options(proprio_ros_common PRIVATE -Wall -Wextra)
set_target_properties(proprio_ros_common PROPERTIES CXX_STANDARD 17)
