add_executable(proprio_bench bench_core.cpp)
target_link_libraries(proprio_bench PRIVATE proprio::proprio benchmark::benchmark benchmark::benchmark_main)
add_executable(proprio_bench_sim bench_sim.cpp)
target_link_libraries(proprio_bench_sim PRIVATE proprio::proprio benchmark::benchmark benchmark::benchmark_main)
if(PROPRIO_HAVE_ROS)
  # The node's latency in a private ROS system (tests/ros/ros_harness.h starts it).
  add_executable(proprio_bench_ros bench_ros.cpp)
  target_include_directories(proprio_bench_ros PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros
                                                    ${PROJECT_SOURCE_DIR}/tests)
  target_include_directories(proprio_bench_ros SYSTEM PRIVATE ${sensor_msgs_INCLUDE_DIRS})
  target_link_libraries(proprio_bench_ros PRIVATE proprio::proprio proprio_msgs ${roscpp_LIBRARIES})
  target_compile_definitions(proprio_bench_ros PRIVATE PROPRIO_ROS_DEVEL="${PROPRIO_ROS_DEVEL}")
  set_target_properties(proprio_bench_ros PROPERTIES CXX_STANDARD 17)
  add_dependencies(proprio_bench_ros proprio_node)
endif()
if(PROPRIO_HAVE_ROS2 AND PROPRIO_BUILD_TESTS)
  # The ROS 2 node's latency on a private DDS network (tests/ros2/dds_harness.h starts it).
  add_executable(proprio_bench_ros2 bench_ros2.cpp)
  target_link_libraries(proprio_bench_ros2 PRIVATE proprio::proprio proprio_ros2_test_types)
  target_compile_definitions(proprio_bench_ros2 PRIVATE
    PROPRIO_ROS2_NODE="$<TARGET_FILE:proprio_ros2>"
    PROPRIO_ROS2_CONFIG="${PROJECT_SOURCE_DIR}/apps/ros2/config")
  add_dependencies(proprio_bench_ros2 proprio_ros2)
endif()
