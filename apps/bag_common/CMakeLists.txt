# Bags <-> recordings whatever the bag's format (ROS 1: apps/ros/bag; ROS 2: apps/ros2/bag2).
add_library(proprio_bag_common STATIC bag_recording.cpp)
target_include_directories(proprio_bag_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(proprio_bag_common PUBLIC proprio::proprio PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(proprio_bag_common PRIVATE -Wall -Wextra)
set_target_properties(proprio_bag_common PROPERTIES CXX_STANDARD 17)
