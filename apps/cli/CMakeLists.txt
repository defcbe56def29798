# The CLI: main.cpp registers one command per file in commands/ (each with its options).
add_executable(proprio
  main.cpp common.cpp closed_loop.cpp option_ranges.cpp
  commands/detect.cpp commands/localize.cpp commands/localize_stages.cpp commands/train.cpp commands/evaluate.cpp
  commands/thresholds.cpp commands/false_alarms.cpp commands/calibrate.cpp commands/demo.cpp commands/react_eval.cpp
  commands/report.cpp commands/synth.cpp commands/simulate.cpp commands/validate.cpp
  commands/summary.cpp commands/info.cpp commands/bag.cpp)
target_include_directories(proprio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(proprio PRIVATE proprio::proprio CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(proprio PRIVATE -Wall -Wextra)
if(PROPRIO_HAVE_ROS OR PROPRIO_HAVE_ROS2_BAGS)
  target_sources(proprio PRIVATE bag_commands.cpp)
endif()
if(PROPRIO_HAVE_ROS)
  target_link_libraries(proprio PRIVATE proprio_bag)
  target_compile_definitions(proprio PRIVATE PROPRIO_WITH_ROSBAG)
endif()
if(PROPRIO_HAVE_ROS2_BAGS)
  target_link_libraries(proprio PRIVATE proprio_bag2)
  target_compile_definitions(proprio PRIVATE PROPRIO_WITH_ROS2BAG)
endif()
