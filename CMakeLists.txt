cmake_minimum_required(VERSION 3.22)
project(proprio VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for clang-tidy (Style.ClangTidy)

option(PROPRIO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PROPRIO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PROPRIO_BUILD_ROS "Build the ROS 1 node and bag commands when ROS 1 is installed" ON)
option(PROPRIO_BUILD_ROS2 "Build the ROS 2 node when Cyclone DDS is installed" ON)
option(PROPRIO_BUILD_PYTHON "Build the Python module (python/) when pybind11 is installed" ON)
option(PROPRIO_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz.sh)" OFF)
if(PROPRIO_BUILD_TESTS OR PROPRIO_BUILD_FUZZERS)
  enable_testing()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt REQUIRED)
find_package(tinyxml2 REQUIRED)  # reading users' URDFs (src/core/model/urdf.cpp)
find_package(Threads REQUIRED)

# Where the built-in robot models live: the source tree for a build, the install prefix
# once installed. PROPRIO_MODELS_DIR in the environment overrides both at run time.
set(PROPRIO_SOURCE_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

add_subdirectory(src)
set(PROPRIO_HAVE_ROS OFF)
set(PROPRIO_HAVE_ROS2 OFF)
set(PROPRIO_HAVE_ROS2_BAGS OFF)
if(PROPRIO_BUILD_ROS OR PROPRIO_BUILD_ROS2)
  add_subdirectory(apps/ros_common)
  add_subdirectory(apps/bag_common)
endif()
if(PROPRIO_BUILD_ROS)
  add_subdirectory(apps/ros)
endif()
if(PROPRIO_BUILD_ROS2)
  enable_language(C)  # Cyclone's idlc writes the message types in C
  add_subdirectory(apps/ros2)
endif()
add_subdirectory(apps/cli)
set(PROPRIO_HAVE_PYTHON OFF)
if(PROPRIO_BUILD_PYTHON)
  include(cmake/python.cmake)
endif()
add_subdirectory(examples)
include(cmake/install.cmake)
if(PROPRIO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(PROPRIO_BUILD_TESTS)
  add_subdirectory(tests)
  # Formatting is part of the checks where clang-format is installed.
  find_program(PROPRIO_CLANG_FORMAT clang-format)
  if(PROPRIO_CLANG_FORMAT)
    file(GLOB_RECURSE PROPRIO_FORMATTED_SOURCES CONFIGURE_DEPENDS
         ${PROJECT_SOURCE_DIR}/include/*.h ${PROJECT_SOURCE_DIR}/src/*.h ${PROJECT_SOURCE_DIR}/src/*.cpp
         ${PROJECT_SOURCE_DIR}/apps/*.h ${PROJECT_SOURCE_DIR}/apps/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.h
         ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/bench/*.cpp
         ${PROJECT_SOURCE_DIR}/examples/*.cpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp
         ${PROJECT_SOURCE_DIR}/fuzz/*.h ${PROJECT_SOURCE_DIR}/python/src/*.h
         ${PROJECT_SOURCE_DIR}/python/src/*.cpp)
    add_test(NAME Style.ClangFormat
             COMMAND ${PROPRIO_CLANG_FORMAT} --dry-run --Werror ${PROPRIO_FORMATTED_SOURCES})
  endif()
  # Each library target includes only the targets it links (tests/style/layering.py).
  find_program(PROPRIO_LAYERING_PYTHON python3)
  if(PROPRIO_LAYERING_PYTHON)
    add_test(NAME Style.Layering COMMAND ${PROPRIO_LAYERING_PYTHON}
             ${PROJECT_SOURCE_DIR}/tests/style/layering.py)
  endif()
  # The checks of .clang-tidy over src/ and apps/ (no function over 120 lines beyond those listed
  # in tests/style/long_functions.txt; names as .clang-tidy states), where clang-tidy is.
  find_program(PROPRIO_CLANG_TIDY clang-tidy)
  find_program(PROPRIO_STYLE_PYTHON python3)
  if(PROPRIO_CLANG_TIDY AND PROPRIO_STYLE_PYTHON)
    add_test(NAME Style.ClangTidy
             COMMAND ${PROPRIO_STYLE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/style/clang_tidy.py
                     ${CMAKE_BINARY_DIR} ${PROPRIO_CLANG_TIDY})
    set_tests_properties(Style.ClangTidy PROPERTIES TIMEOUT 1800)
  endif()
endif()
# The API reference (docs/Doxyfile.in): `cmake --build build --target docs`, where doxygen is.
find_program(PROPRIO_DOXYGEN doxygen)
if(PROPRIO_DOXYGEN)
  configure_file(docs/Doxyfile.in ${CMAKE_BINARY_DIR}/Doxyfile @ONLY)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/docs/api)
  add_custom_target(docs COMMAND ${PROPRIO_DOXYGEN} ${CMAKE_BINARY_DIR}/Doxyfile
                    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} COMMENT "doxygen: build/docs/api/html")
  if(PROPRIO_BUILD_TESTS)
    add_test(NAME Style.Doxygen COMMAND ${PROPRIO_DOXYGEN} ${CMAKE_BINARY_DIR}/Doxyfile
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    # @param / @return on every documented function of the public headers
    # (tests/style/undocumented_params.txt lists the exceptions; it is empty).
    find_program(PROPRIO_DOC_PYTHON python3)
    if(PROPRIO_DOC_PYTHON)
      add_test(NAME Style.DoxygenParams
               COMMAND ${PROPRIO_DOC_PYTHON} ${PROJECT_SOURCE_DIR}/tests/style/doxygen_params.py
                       ${CMAKE_BINARY_DIR} ${PROPRIO_DOXYGEN})
    endif()
  endif()
endif()
if(PROPRIO_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "proprio: Google Benchmark not found, benchmarks are not built")
  endif()
endif()
