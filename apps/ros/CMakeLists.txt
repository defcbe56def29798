# The ROS 1 adapter: message package proprio_msgs, the collision node, and the bag library the
# CLI's import-bag / export-bag use. Built when Debian's ROS 1 packages are installed.
#
# rosbag_storage's CMake package asks for pluginlib, whose own package pulls in ament and a
# Python helper that Debian does not ship with it; rosbag_storage's library links its plugin
# loader itself, so pluginlib is marked found instead of searched for.
set(pluginlib_FOUND TRUE)
find_package(roscpp QUIET)
find_package(rosbag_storage QUIET)
find_package(std_msgs QUIET)
find_package(sensor_msgs QUIET)
find_package(geometry_msgs QUIET)
find_package(visualization_msgs QUIET)
# The generators run under Debian's Python, which has genmsg (an env python3 earlier on PATH,
# such as a pyenv one, may not).
find_program(PROPRIO_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(PROPRIO_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_program(PROPRIO_GENPY genmsg_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
set(PROPRIO_ROS_MISSING "")
foreach(pkg roscpp rosbag_storage std_msgs sensor_msgs geometry_msgs visualization_msgs)
  if(NOT ${pkg}_FOUND)
    list(APPEND PROPRIO_ROS_MISSING ${pkg})
  endif()
endforeach()
if(NOT PROPRIO_GENCPP)
  list(APPEND PROPRIO_ROS_MISSING "gencpp (ros-message-generation)")
endif()
if(PROPRIO_ROS_MISSING)
  message(STATUS "proprio: ROS 1 not complete (missing: ${PROPRIO_ROS_MISSING}); the node and "
                 "the bag commands are not built")
  set(PROPRIO_HAVE_ROS OFF PARENT_SCOPE)
  return()
endif()
set(PROPRIO_HAVE_ROS ON PARENT_SCOPE)
message(STATUS "proprio: building the ROS 1 node and the bag commands")

# A devel space roslaunch and rospack understand: build/ros/<package>/ with its package.xml,
# launch and config files, and the node inside (rospack finds packages on ROS_PACKAGE_PATH,
# roslaunch finds a node by name inside its package). build/ros/setup.bash sets the paths.
set(PROPRIO_ROS_DEVEL ${CMAKE_BINARY_DIR}/ros)
set(PROPRIO_ROS_DEVEL ${PROPRIO_ROS_DEVEL} PARENT_SCOPE)
set(pkg_dir ${PROPRIO_ROS_DEVEL}/proprio_ros)
set(msgs_dir ${PROPRIO_ROS_DEVEL}/proprio_msgs)
file(MAKE_DIRECTORY ${pkg_dir} ${msgs_dir}/msg ${PROPRIO_ROS_DEVEL}/include/proprio_msgs
     ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/msg)
configure_file(package.xml ${pkg_dir}/package.xml COPYONLY)
configure_file(msg/package.xml ${msgs_dir}/package.xml COPYONLY)
foreach(f launch/iiwa14.launch launch/panda.launch config/iiwa14.yaml config/panda.yaml)
  configure_file(${f} ${pkg_dir}/${f} COPYONLY)
endforeach()
file(WRITE ${PROPRIO_ROS_DEVEL}/setup.bash
  "# source this file to use proprio's ROS packages from the build tree\n"
  "export ROS_PACKAGE_PATH=${PROPRIO_ROS_DEVEL}\${ROS_PACKAGE_PATH:+:\$ROS_PACKAGE_PATH}\n"
  "export PYTHONPATH=${PROPRIO_ROS_DEVEL}/python\${PYTHONPATH:+:\$PYTHONPATH}\n")

# Messages: C++ headers (gencpp) for the node and tests, Python modules (genpy) for rostopic.
set(msg_names CollisionEvent CollisionState ReactionCommand)
set(msg_headers "")
set(msg_py "")
set(inc -Iproprio_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg -Istd_msgs:/usr/share/std_msgs/msg
    -Igeometry_msgs:/usr/share/geometry_msgs/msg)
foreach(m ${msg_names})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/msg/${m}.msg)
  configure_file(${src} ${msgs_dir}/msg/${m}.msg COPYONLY)
  set(h ${PROPRIO_ROS_DEVEL}/include/proprio_msgs/${m}.h)
  add_custom_command(OUTPUT ${h}
    COMMAND ${PROPRIO_ROS_PYTHON} ${PROPRIO_GENCPP} ${src} -p proprio_msgs -o ${PROPRIO_ROS_DEVEL}/include/proprio_msgs
            -e /usr/share/gencpp ${inc}
    DEPENDS ${src} COMMENT "gencpp proprio_msgs/${m}" VERBATIM)
  list(APPEND msg_headers ${h})
  if(PROPRIO_GENPY)
    set(py ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/msg/_${m}.py)
    add_custom_command(OUTPUT ${py}
      COMMAND ${PROPRIO_ROS_PYTHON} ${PROPRIO_GENPY} ${src} -p proprio_msgs -o ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/msg ${inc}
      DEPENDS ${src} COMMENT "genpy proprio_msgs/${m}" VERBATIM)
    list(APPEND msg_py ${py})
  endif()
endforeach()
if(PROPRIO_GENPY)
  set(init ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/msg/__init__.py)
  add_custom_command(OUTPUT ${init}
    COMMAND ${PROPRIO_ROS_PYTHON} ${PROPRIO_GENPY} --initpy -p proprio_msgs -o ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/msg
    COMMAND ${CMAKE_COMMAND} -E touch ${PROPRIO_ROS_DEVEL}/python/proprio_msgs/__init__.py
    DEPENDS ${msg_py} VERBATIM)
  list(APPEND msg_py ${init})
endif()
add_custom_target(proprio_msgs_generate DEPENDS ${msg_headers} ${msg_py})
add_library(proprio_msgs INTERFACE)
add_dependencies(proprio_msgs proprio_msgs_generate)
target_include_directories(proprio_msgs SYSTEM INTERFACE ${PROPRIO_ROS_DEVEL}/include
  ${roscpp_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS})
target_link_libraries(proprio_msgs INTERFACE ${roscpp_LIBRARIES})

# The node.
add_executable(proprio_node proprio_node.cpp)
target_link_libraries(proprio_node PRIVATE proprio::pipeline proprio_ros_common proprio_msgs
  ${roscpp_LIBRARIES})
target_include_directories(proprio_node SYSTEM PRIVATE ${sensor_msgs_INCLUDE_DIRS}
  ${visualization_msgs_INCLUDE_DIRS})
set_target_properties(proprio_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${pkg_dir})
target_compile_options(proprio_node PRIVATE -Wall -Wextra)

# Bags <-> recordings, for the CLI. rosbag/bag.h includes pluginlib's and class_loader's
# headers (and they rcpputils' and rcutils'), which Debian installs one directory deeper.
find_path(PROPRIO_PLUGINLIB_INCLUDE pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(PROPRIO_CLASS_LOADER_INCLUDE class_loader/class_loader.hpp PATH_SUFFIXES class_loader
          REQUIRED)
find_path(PROPRIO_RCPPUTILS_INCLUDE rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils REQUIRED)
find_path(PROPRIO_RCUTILS_INCLUDE rcutils/types.h PATH_SUFFIXES rcutils REQUIRED)
find_path(PROPRIO_AMENT_INDEX_INCLUDE ament_index_cpp/get_package_prefix.hpp
          PATH_SUFFIXES ament_index_cpp REQUIRED)
find_library(PROPRIO_CLASS_LOADER_LIB class_loader REQUIRED)
find_library(PROPRIO_AMENT_INDEX_LIB ament_index_cpp REQUIRED)
find_library(PROPRIO_RCPPUTILS_LIB rcpputils REQUIRED)
find_library(PROPRIO_RCUTILS_LIB rcutils REQUIRED)
add_library(proprio_bag STATIC bag/bag_io.cpp bag/bag_check.cpp)
target_include_directories(proprio_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bag)
set(PROPRIO_ROS_BAG_INCLUDES ${rosbag_storage_INCLUDE_DIRS}
  ${PROPRIO_PLUGINLIB_INCLUDE} ${PROPRIO_CLASS_LOADER_INCLUDE} ${PROPRIO_RCPPUTILS_INCLUDE}
  ${PROPRIO_RCUTILS_INCLUDE} ${PROPRIO_AMENT_INDEX_INCLUDE}
  ${roscpp_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS})
set(PROPRIO_ROS_BAG_INCLUDES ${PROPRIO_ROS_BAG_INCLUDES} PARENT_SCOPE)
set(PROPRIO_ROS_BAG_LIBRARIES ${rosbag_storage_LIBRARIES} ${roscpp_LIBRARIES}
  ${PROPRIO_CLASS_LOADER_LIB} ${PROPRIO_AMENT_INDEX_LIB} ${PROPRIO_RCPPUTILS_LIB}
  ${PROPRIO_RCUTILS_LIB})
set(PROPRIO_ROS_BAG_LIBRARIES ${PROPRIO_ROS_BAG_LIBRARIES} PARENT_SCOPE)
target_include_directories(proprio_bag SYSTEM PRIVATE ${PROPRIO_ROS_BAG_INCLUDES})
target_link_libraries(proprio_bag PUBLIC proprio::proprio proprio_bag_common
  PRIVATE ${PROPRIO_ROS_BAG_LIBRARIES} nlohmann_json::nlohmann_json)
target_compile_options(proprio_bag PRIVATE -Wall -Wextra)
# ROS 1's message headers use std::allocator<void>::rebind, removed in C++20: the adapters
# compile as C++17 (proprio's public headers are C++17 for this reason).
set_target_properties(proprio_node proprio_bag PROPERTIES CXX_STANDARD 17)
