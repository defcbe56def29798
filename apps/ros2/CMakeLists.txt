# The ROS 2 adapter on Cyclone DDS (no rclcpp): the message types generated from .msg files to
# DDS IDL (msg_to_idl.py) and to C (Cyclone's idlc), the DDS/ROS 2 conventions library
# proprio_ros2_dds, the node proprio_ros2, and a colcon package proprio_msgs for ROS 2 users'
# tools. Built when Cyclone DDS 0.10 (cyclonedds-dev, cyclonedds-tools) and yaml-cpp are installed.
find_package(CycloneDDS 0.10 QUIET)
find_package(yaml-cpp QUIET)
find_program(PROPRIO_IDLC idlc)
find_program(PROPRIO_ROS2_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CycloneDDS_FOUND OR NOT yaml-cpp_FOUND OR NOT PROPRIO_IDLC)
  message(STATUS "proprio: Cyclone DDS, idlc or yaml-cpp missing; the ROS 2 node is not built")
  set(PROPRIO_HAVE_ROS2 OFF PARENT_SCOPE)
  return()
endif()
set(PROPRIO_HAVE_ROS2 ON PARENT_SCOPE)
message(STATUS "proprio: building the ROS 2 node (Cyclone DDS ${CycloneDDS_VERSION})")

# The messages proprio speaks: its own (apps/ros/msg, the same files as the ROS 1 package) and
# the standard ones (interfaces/, copied from ROS 2 Humble; the wire format of these is the same
# in Jazzy), with rmw_dds_common's discovery type in both layouts.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${gen})
set(PROPRIO_ROS2_TYPES sensor_msgs/JointState std_msgs/String proprio_msgs/CollisionState
    proprio_msgs/CollisionEvent proprio_msgs/ReactionCommand geometry_msgs/WrenchStamped
    geometry_msgs/PointStamped visualization_msgs/MarkerArray rmw_dds_common/ParticipantEntitiesInfo
    franka_msgs/FrankaRobotState lbr_fri_idl/LBRState)
file(GLOB_RECURSE msg_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/interfaces/*.msg
     ${PROJECT_SOURCE_DIR}/apps/ros/msg/*.msg)
set(generator ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_idl.py)
add_custom_command(OUTPUT ${gen}/proprio_ros2_types.idl ${gen}/proprio_ros2_definitions.h
  COMMAND ${PROPRIO_ROS2_PYTHON} ${generator} --out ${gen}/proprio_ros2_types.idl
          --definitions ${gen}/proprio_ros2_definitions.h
          ${CMAKE_CURRENT_SOURCE_DIR}/interfaces proprio_msgs=${PROJECT_SOURCE_DIR}/apps/ros/msg
          -- ${PROPRIO_ROS2_TYPES}
  DEPENDS ${generator} ${msg_files} COMMENT "msg_to_idl: proprio_ros2_types.idl" VERBATIM)
add_custom_command(OUTPUT ${gen}/proprio_ros2_jazzy_types.idl
  COMMAND ${PROPRIO_ROS2_PYTHON} ${generator} --out ${gen}/proprio_ros2_jazzy_types.idl
          --module-prefix proprio_jazzy_ ${CMAKE_CURRENT_SOURCE_DIR}/interfaces/jazzy
          -- rmw_dds_common/ParticipantEntitiesInfo
  DEPENDS ${generator} ${msg_files} COMMENT "msg_to_idl: proprio_ros2_jazzy_types.idl" VERBATIM)
set(type_sources "")
foreach(t proprio_ros2_types proprio_ros2_jazzy_types)
  add_custom_command(OUTPUT ${gen}/${t}.c ${gen}/${t}.h
    COMMAND ${PROPRIO_IDLC} -o ${gen} ${gen}/${t}.idl
    DEPENDS ${gen}/${t}.idl COMMENT "idlc ${t}.idl" VERBATIM)
  list(APPEND type_sources ${gen}/${t}.c)
endforeach()

add_library(proprio_ros2_dds STATIC dds/ros_names.cpp dds/ros_args.cpp dds/dds_node.cpp
            ${type_sources})
target_include_directories(proprio_ros2_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dds ${gen})
target_link_libraries(proprio_ros2_dds PUBLIC CycloneDDS::ddsc yaml-cpp proprio_ros_common)
target_compile_options(proprio_ros2_dds PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>)

# ROS 2 bags (MCAP and SQLite storage) <-> recordings, for the CLI's import-bag / export-bag.
find_path(PROPRIO_ZSTD_INCLUDE zstd.h)
find_library(PROPRIO_ZSTD_LIB zstd)
find_path(PROPRIO_LZ4_INCLUDE lz4frame.h)
find_library(PROPRIO_LZ4_LIB lz4)
find_package(SQLite3 QUIET)
if(PROPRIO_ZSTD_LIB AND PROPRIO_LZ4_LIB AND SQLite3_FOUND)
  add_library(proprio_bag2 STATIC bag2/mcap.cpp bag2/db3.cpp bag2/rosbag2.cpp)
  target_include_directories(proprio_bag2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bag2
                             PRIVATE ${PROPRIO_ZSTD_INCLUDE} ${PROPRIO_LZ4_INCLUDE})
  target_link_libraries(proprio_bag2 PUBLIC proprio_ros2_dds proprio_bag_common
                        PRIVATE ${PROPRIO_ZSTD_LIB} ${PROPRIO_LZ4_LIB} SQLite::SQLite3)
  target_compile_options(proprio_bag2 PRIVATE -Wall -Wextra)
  set(PROPRIO_HAVE_ROS2_BAGS ON PARENT_SCOPE)
else()
  message(STATUS "proprio: libzstd, liblz4 or libsqlite3 missing; ROS 2 bags are not read or "
                 "written")
  set(PROPRIO_HAVE_ROS2_BAGS OFF PARENT_SCOPE)
endif()

add_executable(proprio_ros2 proprio_ros2_node.cpp)
target_link_libraries(proprio_ros2 PRIVATE proprio_ros2_dds proprio::pipeline)
target_compile_options(proprio_ros2 PRIVATE -Wall -Wextra)

# A colcon package of proprio's messages for ROS 2 workspaces (docs/guide/ros2.md): the .msg
# files of apps/ros/msg with an ament package.xml and CMakeLists.txt.
set(PROPRIO_ROS2_MSGS ${CMAKE_BINARY_DIR}/ros2/proprio_msgs)
file(MAKE_DIRECTORY ${PROPRIO_ROS2_MSGS}/msg)
configure_file(proprio_msgs/package.xml ${PROPRIO_ROS2_MSGS}/package.xml COPYONLY)
configure_file(proprio_msgs/CMakeLists.txt ${PROPRIO_ROS2_MSGS}/CMakeLists.txt COPYONLY)
foreach(m CollisionEvent CollisionState ReactionCommand)
  configure_file(${PROJECT_SOURCE_DIR}/apps/ros/msg/${m}.msg ${PROPRIO_ROS2_MSGS}/msg/${m}.msg
                 COPYONLY)
endforeach()
set(PROPRIO_ROS2_GENERATED ${gen} PARENT_SCOPE)
set(PROPRIO_IDLC ${PROPRIO_IDLC} PARENT_SCOPE)
set(PROPRIO_ROS2_PYTHON ${PROPRIO_ROS2_PYTHON} PARENT_SCOPE)
