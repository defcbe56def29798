# Programs built against proprio like any user's. In the project's build they use its targets;
# on their own they find an installed proprio:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
cmake_minimum_required(VERSION 3.22)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(proprio_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(proprio 0.2 REQUIRED)
endif()

add_executable(example_core_only core_only.cpp)
target_link_libraries(example_core_only PRIVATE proprio::core)
add_executable(example_stream_monitor stream_monitor.cpp)
target_link_libraries(example_stream_monitor PRIVATE proprio::core proprio::sim)
find_package(Threads REQUIRED)
add_executable(example_control_loop control_loop.cpp)
target_link_libraries(example_control_loop PRIVATE proprio::pipeline proprio::sim Threads::Threads)

if(PROPRIO_BUILD_TESTS)
  # Examples run as tests so they cannot rot.
  add_test(NAME Example.StreamMonitor COMMAND example_stream_monitor)
  add_test(NAME Example.CoreOnly COMMAND example_core_only)
  add_test(NAME Example.ControlLoop COMMAND example_control_loop 4)
  # proprio::core's link line holds neither NLopt nor OpenCV (nor the simulator's code).
  add_test(NAME Targets.CoreLinksNoNloptNorOpencv
           COMMAND sh -c "ldd \"$1\" && ! ldd \"$1\" | grep -Ei 'nlopt|opencv'" sh
                   $<TARGET_FILE:example_core_only>)
endif()
