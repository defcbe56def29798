find_package(GTest REQUIRED)
# Orocos KDL and kdl_parser: the independent dynamics the tests cross-check ours against.
# kdl_parser's CMake package pulls in ament/pluginlib (and a Python helper), so it is found
# as a plain library instead.
find_package(orocos_kdl REQUIRED)
find_library(PROPRIO_KDL_PARSER_LIB kdl_parser REQUIRED)
find_path(PROPRIO_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)
include(GoogleTest)

# Test helpers shared by every test program (tolerance checks, the malloc counter).
add_library(proprio_test_support STATIC support/alloc_counter.cpp)
target_include_directories(proprio_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(proprio_test_support PUBLIC proprio::proprio GTest::gtest GTest::gtest_main)

function(proprio_test_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE proprio_test_support)
  target_compile_definitions(${name} PRIVATE
    PROPRIO_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    PROPRIO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PROPRIO_TEST_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    PROPRIO_CLI="$<TARGET_FILE:proprio>")
endfunction()
function(proprio_add_test name)
  proprio_test_executable(${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
# Tests that stream at real time (the ROS node) run alone: beside a training test on both
# cores the node drops messages (measured: 9455 of 12000 states under ctest -j2).
function(proprio_add_serial_test name)
  proprio_test_executable(${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
endfunction()

proprio_add_test(test_robot_model core/model/robot_model_test.cpp core/model/skeleton_test.cpp
                 core/model/urdf_test.cpp)
proprio_add_test(test_dynamics core/dynamics/dynamics_test.cpp)
target_include_directories(test_dynamics PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PROPRIO_KDL_PARSER_INCLUDE})
target_link_libraries(test_dynamics PRIVATE ${PROPRIO_KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES})
proprio_add_test(test_estimation core/estimation/estimators_test.cpp
                 core/estimation/filters_test.cpp)
proprio_add_test(test_detection core/detection/detector_test.cpp core/detection/monitor_test.cpp
                 core/detection/realtime_test.cpp core/detection/adaptive_thresholds_test.cpp
                 core/detection/model_fit_test.cpp core/detection/payload_test.cpp
                 core/detection/options_test.cpp)
proprio_add_test(test_calibration train/calibration/calibration_test.cpp)
proprio_add_test(test_io core/io/recording_test.cpp core/io/atomic_file_test.cpp
                 core/io/robustness_test.cpp)
proprio_add_test(test_util core/util/parallel_test.cpp)
proprio_add_test(test_eval train/eval/detection_eval_test.cpp train/eval/false_alarms_test.cpp)
proprio_add_test(test_cli apps/cli_test.cpp apps/realdata_test.cpp apps/robustness_cli_test.cpp)
add_dependencies(test_cli proprio)
proprio_add_test(test_sim sim/simulator_test.cpp sim/options_test.cpp sim/validate_test.cpp
                 sim/paper_preset_test.cpp)
target_link_libraries(test_sim PRIVATE mujoco::mujoco)
proprio_add_test(test_localization localization/localization_test.cpp localization/options_test.cpp
                 localization/contact_tracker_test.cpp localization/several_contacts_test.cpp
                 localization/rise_test.cpp localization/event_localizer_test.cpp
                 localization/tracker_kernels_test.cpp)
# The kernels' tests include their private header (src/localization).
target_include_directories(test_localization PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(test_localization PRIVATE mujoco::mujoco)
proprio_add_test(test_learn train/learn/learning_test.cpp)
proprio_add_test(test_learned learned/learned_test.cpp)
proprio_add_test(test_live core/live/live_input_test.cpp)
proprio_add_test(test_soak pipeline/soak_test.cpp)
proprio_add_test(test_report train/report/report_test.cpp)
proprio_add_test(test_reaction core/reaction/reaction_test.cpp)
proprio_add_test(test_pipeline pipeline/pipeline_test.cpp pipeline/spsc_queue_test.cpp
                 pipeline/analysis_test.cpp)
target_link_libraries(test_report PRIVATE nlohmann_json::nlohmann_json)

# ROS 1: bags and the live node (built when apps/ros is).
if(PROPRIO_HAVE_ROS)
  proprio_add_test(test_bag ros/bag_test.cpp)
  target_link_libraries(test_bag PRIVATE proprio_bag ${PROPRIO_ROS_BAG_LIBRARIES})
  target_include_directories(test_bag SYSTEM PRIVATE ${PROPRIO_ROS_BAG_INCLUDES})
  set_target_properties(test_bag PROPERTIES CXX_STANDARD 17)
endif()
if(PROPRIO_HAVE_ROS)
  proprio_add_serial_test(test_ros_node ros/node_test.cpp)
  target_link_libraries(test_ros_node PRIVATE proprio_msgs ${roscpp_LIBRARIES})
  target_include_directories(test_ros_node SYSTEM PRIVATE ${sensor_msgs_INCLUDE_DIRS})
  target_compile_definitions(test_ros_node PRIVATE PROPRIO_ROS_DEVEL="${PROPRIO_ROS_DEVEL}")
  set_target_properties(test_ros_node PROPERTIES CXX_STANDARD 17)
  add_dependencies(test_ros_node proprio_node)
endif()

# ROS 2: the node on Cyclone DDS, against a test participant with its own hand-written types.
if(PROPRIO_HAVE_ROS2)
  find_package(CycloneDDS 0.10 REQUIRED)
  # The CDR check runs Node.js over tests/ros2/js (npm ci: scripts/install-deps.sh).
  find_program(PROPRIO_NODEJS NAMES node nodejs)
  if(NOT PROPRIO_NODEJS)
    set(PROPRIO_NODEJS node)
  endif()
  proprio_add_test(test_ros2 ros2/names_test.cpp ros2/cdr_test.cpp)
  target_link_libraries(test_ros2 PRIVATE proprio_ros2_dds nlohmann_json::nlohmann_json)
  if(PROPRIO_HAVE_ROS2_BAGS)
    target_sources(test_ros2 PRIVATE ros2/bag2_test.cpp)
    target_link_libraries(test_ros2 PRIVATE proprio_bag2)
  endif()
  target_compile_definitions(test_ros2 PRIVATE PROPRIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PROPRIO_NODEJS="${PROPRIO_NODEJS}")
  set(ros2_test_gen ${CMAKE_CURRENT_BINARY_DIR}/ros2_generated)
  file(MAKE_DIRECTORY ${ros2_test_gen})
  add_custom_command(OUTPUT ${ros2_test_gen}/test_types.c ${ros2_test_gen}/test_types.h
    COMMAND ${PROPRIO_IDLC} -o ${ros2_test_gen} ${CMAKE_CURRENT_SOURCE_DIR}/ros2/test_types.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2/test_types.idl COMMENT "idlc test_types.idl" VERBATIM)
  # franka_msgs/FrankaRobotState for the test's publisher, under modules of its own (test_...):
  # generated (its hand-written IDL would be 120 lines), its layout checked against foxglove's
  # by Ros2Cdr.
  add_custom_command(OUTPUT ${ros2_test_gen}/test_franka_types.idl
    COMMAND ${PROPRIO_ROS2_PYTHON} ${PROJECT_SOURCE_DIR}/apps/ros2/msg_to_idl.py
            --out ${ros2_test_gen}/test_franka_types.idl --module-prefix test_
            ${PROJECT_SOURCE_DIR}/apps/ros2/interfaces -- franka_msgs/FrankaRobotState
    DEPENDS ${PROJECT_SOURCE_DIR}/apps/ros2/msg_to_idl.py VERBATIM)
  add_custom_command(OUTPUT ${ros2_test_gen}/test_franka_types.c ${ros2_test_gen}/test_franka_types.h
    COMMAND ${PROPRIO_IDLC} -o ${ros2_test_gen} ${ros2_test_gen}/test_franka_types.idl
    DEPENDS ${ros2_test_gen}/test_franka_types.idl VERBATIM)
  # The test participant's own types (hand-written IDL), for the node test and bench_ros2.
  add_library(proprio_ros2_test_types STATIC ${ros2_test_gen}/test_types.c
              ${ros2_test_gen}/test_franka_types.c)
  target_include_directories(proprio_ros2_test_types PUBLIC ${ros2_test_gen}
                             ${CMAKE_CURRENT_SOURCE_DIR}/ros2 ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(proprio_ros2_test_types PUBLIC CycloneDDS::ddsc)
  proprio_add_serial_test(test_ros2_node ros2/node_test.cpp)
  target_link_libraries(test_ros2_node PRIVATE proprio_ros2_test_types
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(test_ros2_node PRIVATE PROPRIO_ROS2_NODE="$<TARGET_FILE:proprio_ros2>"
    PROPRIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PROPRIO_NODEJS="${PROPRIO_NODEJS}"
    PROPRIO_ROS2_CONFIG="${PROJECT_SOURCE_DIR}/apps/ros2/config")
  add_dependencies(test_ros2_node proprio_ros2)
endif()

# The public headers stay C++17: every one of include/proprio (found anew at each configure, so
# none is left out) included by one source built as C++17 in every test build.
file(GLOB PROPRIO_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/proprio/*.h
     ${PROJECT_SOURCE_DIR}/include/proprio/*/*.h)
set(PROPRIO_HEADERS_CXX17 "// Generated by tests/CMakeLists.txt: every public header, as C++17.\n")
foreach(h IN LISTS PROPRIO_PUBLIC_HEADERS)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${h})
  string(APPEND PROPRIO_HEADERS_CXX17 "#include \"${rel}\"\n")
endforeach()
string(APPEND PROPRIO_HEADERS_CXX17 "int proprioHeadersCompileAsCxx17() { return 17; }\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/headers_cxx17.cpp CONTENT "${PROPRIO_HEADERS_CXX17}")
add_library(proprio_headers_cxx17 OBJECT ${CMAKE_CURRENT_BINARY_DIR}/headers_cxx17.cpp)
target_link_libraries(proprio_headers_cxx17 PRIVATE proprio::proprio)
set_target_properties(proprio_headers_cxx17 PROPERTIES CXX_STANDARD 17)
add_dependencies(proprio_test_support proprio_headers_cxx17)

# cmake --install into a temporary prefix, then examples/ built against it with find_package.
add_test(NAME Install.OutsideProjectBuildsAndRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/outside_project.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.OutsideProjectBuildsAndRuns PROPERTIES TIMEOUT 600)
