# libFuzzer targets (clang: configure with CMAKE_CXX_COMPILER=clang++ and
# -DPROPRIO_BUILD_FUZZERS=ON; scripts/fuzz.sh does it). The library is compiled with
# -fsanitize=fuzzer-no-link,address,undefined by that script, so coverage guides the fuzzer
# through proprio's own code. Each target is also a CTest (Fuzz.NAME) that runs for
# PROPRIO_FUZZ_SECONDS from the seed corpus in fuzz/corpus/NAME.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "proprio: PROPRIO_BUILD_FUZZERS needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
set(PROPRIO_FUZZ_SECONDS 20 CACHE STRING "Seconds each Fuzz.* CTest runs its target")

function(proprio_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME Fuzz.${name}
           COMMAND ${name} -max_total_time=${PROPRIO_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10
                   -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endfunction()

proprio_fuzzer(fuzz_recording proprio::proprio)
proprio_fuzzer(fuzz_calibration proprio::proprio)
proprio_fuzzer(fuzz_model_set proprio::proprio nlohmann_json::nlohmann_json ${PROPRIO_OPENCV_ML}
               ${PROPRIO_OPENCV_CORE})
target_include_directories(fuzz_model_set SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
proprio_fuzzer(fuzz_events_json proprio::proprio nlohmann_json::nlohmann_json)
proprio_fuzzer(fuzz_report_events proprio::proprio)
proprio_fuzzer(fuzz_urdf proprio::proprio tinyxml2::tinyxml2)
if(PROPRIO_HAVE_ROS)
  proprio_fuzzer(fuzz_bag proprio_bag)
  set_target_properties(fuzz_bag PROPERTIES CXX_STANDARD 17)
  # rosbag's encryption plugins, kept loaded for the whole run (fuzz_bag.cpp says why).
  find_library(PROPRIO_ROSBAG_PLUGINS rosbag_default_encryption_plugins PATH_SUFFIXES ros)
  if(PROPRIO_ROSBAG_PLUGINS)
    target_compile_definitions(fuzz_bag PRIVATE PROPRIO_ROSBAG_PLUGINS="${PROPRIO_ROSBAG_PLUGINS}")
  endif()
  target_link_libraries(fuzz_bag PRIVATE ${CMAKE_DL_LIBS})
endif()
if(PROPRIO_HAVE_ROS2_BAGS)
  proprio_fuzzer(fuzz_mcap proprio_bag2)
endif()
